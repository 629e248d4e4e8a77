# Figures of paper 001 from DIR/cmg_slew.csv (the cmg_slew_evaluator node, from truth).
if (!exists("dir")) dir = "."
csv = dir."/cmg_slew.csv"
set datafile separator ","
set terminal pngcairo size 1200,500 font ",10"
set grid
set xlabel "t [s]"

set output dir."/plots/quaternion.png"
set title "Attitude relative to the orbital frame L (scalar first)"
plot csv using 1:2 with lines title "q0", csv using 1:3 with lines title "q1", \
     csv using 1:4 with lines title "q2", csv using 1:5 with lines title "q3"

set output dir."/plots/psi_delta.png"
set title "Singularity measure Psi = det(B B^T) and the momentum split Delta"
set ylabel "[-]"
plot csv using 1:9 with lines lw 2 title "Psi", csv using 1:8 with lines lw 2 title "Delta"

set output dir."/plots/gimbals.png"
set title "Gimbal angles and rates"
set ylabel "angle [deg]"
set y2label "rate [deg/s]"
set y2tics
plot csv using 1:10 with lines title "a1", csv using 1:11 with lines title "a2", \
     csv using 1:12 with lines title "a3", csv using 1:13 with lines title "a4", \
     csv using 1:14 axes x1y2 with lines dt 2 title "u1", csv using 1:15 axes x1y2 with lines dt 2 title "u2", \
     csv using 1:16 axes x1y2 with lines dt 2 title "u3", csv using 1:17 axes x1y2 with lines dt 2 title "u4"
unset y2tics
unset y2label

set output dir."/plots/error.png"
set title "Pointing error to the target"
set ylabel "[arcmin]"
set logscale y
plot csv using 1:($6 > 1e-4 ? $6 : 1e-4) with lines lw 2 title "error"
unset logscale y
