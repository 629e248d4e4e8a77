# Paper 002, figures 7-14: perigee height and RAAN-drift deviation with and without corrections, with the
# bounds, from DIR/maintenance_{none,naive,paper}.csv (satsim-ground maintain).
#   gnuplot -e "dir='DIR'; hp_min=1000; hp_max=1120; raan_max=1" maintenance.gp
if (!exists("dir")) dir = "."
if (!exists("hp_min")) hp_min = 1000
if (!exists("hp_max")) hp_max = 1120
if (!exists("raan_max")) raan_max = 1
set datafile separator ","
set terminal pngcairo size 1400,800 font ",10" noenhanced
set output dir."/plots/fig7_14_maintenance.png"
set multiplot layout 2,1 title "Orbit maintenance: without corrections, the naive planner, the paper's planner"
set grid
set key outside right
set xlabel "time [days]"
set ylabel "perigee height [km]"
plot dir."/maintenance_none.csv" every ::1 using 1:2 with lines lc rgb "#bbbbbb" title "no corrections", \
     dir."/maintenance_naive.csv" every ::1 using 1:2 with lines lc rgb "#ee6677" title "naive", \
     dir."/maintenance_paper.csv" every ::1 using 1:2 with lines lw 2 lc rgb "#4477aa" title "paper's rules", \
     hp_min with lines dt 2 lc rgb "black" title "bounds", hp_max with lines dt 2 lc rgb "black" notitle
set ylabel "RAAN-drift deviation [deg]"
plot dir."/maintenance_none.csv" every ::1 using 1:3 with lines lc rgb "#bbbbbb" title "no corrections", \
     dir."/maintenance_naive.csv" every ::1 using 1:3 with lines lc rgb "#ee6677" title "naive", \
     dir."/maintenance_paper.csv" every ::1 using 1:3 with lines lw 2 lc rgb "#4477aa" title "paper's rules", \
     raan_max with lines dt 2 lc rgb "black" title "bounds", -raan_max with lines dt 2 lc rgb "black" notitle
unset multiplot
