# Paper 002, figure 6: the orbits on which the correction attitude can be built near the apogee and the
# perigee, from DIR/allowed_orbits.csv (satsim-ground allowed).  gnuplot -e "dir='DIR'" allowed_orbits.gp
if (!exists("dir")) dir = "."
csv = dir."/allowed_orbits.csv"
set datafile separator ","
set terminal pngcairo size 1400,800 font ",10"
set output dir."/plots/fig6_allowed_orbits.png"
set multiplot layout 2,1 title "Fig. 6: orbits where the correction attitude can be built (a mark = allowed)"
set grid
set xlabel "orbit number"
set yrange [-0.5:2.5]
set ytics ("apogee and perigee" 0, "perigee window" 1, "apogee window" 2)
plot csv every ::1 using 1:(column(5) > 0 ? 2 : 1/0) with points pt 7 ps 0.25 lc rgb "#4477aa" notitle, \
     csv every ::1 using 1:(column(6) > 0 ? 1 : 1/0) with points pt 7 ps 0.25 lc rgb "#ee6677" notitle, \
     csv every ::1 using 1:(column(7) > 0 ? 0 : 1/0) with points pt 7 ps 0.25 lc rgb "#228833" notitle
set yrange [*:*]
set ytics auto
set ylabel "[deg]"
set title "the Sun in the orbit-plane frame: S1 (longitude from the perigee), S2 (height over the orbit plane)"
plot csv every ::1 using 1:3 with lines lc rgb "#4477aa" title "S1", \
     csv every ::1 using 1:4 with lines lc rgb "#ee6677" title "S2", \
     30 with lines dt 2 lc rgb "black" title "psi = 30 deg", -30 with lines dt 2 lc rgb "black" notitle
unset multiplot

# Figures 7-8 without corrections: the predicted perigee height and RAAN-drift deviation.
set terminal pngcairo size 1400,700 font ",10" noenhanced
set output dir."/plots/fig7_uncontrolled_hp_raan.png"
unset title
set multiplot layout 2,1 title "Prediction without corrections (J2..J6 + Sun + Moon)"
set xlabel "time [days]"
set ylabel "perigee height [km]"
plot csv every ::1 using 2:10 with lines lc rgb "#4477aa" title "perigee height"
set ylabel "RAAN-drift deviation [deg]"
plot csv every ::1 using 2:15 with lines lc rgb "#ee6677" title "Omega - Omega0 - (dOmega/dt nominal) t"
unset multiplot
