# Paper 002, figures 7-14 for the closed-loop run: perigee height and RAAN-drift deviation per revolution
# with the corrections (from truth, the maintenance_evaluator node), without them, and the library's
# closed loop without DDS, with the bounds; the burns as impulses. Run by the launcher:
#   gnuplot -e "dir='RUN_DIR'" molniya_maintenance.gp  -> RUN_DIR/plots/*.png
if (!exists("dir")) dir = "."
run = dir."/maintenance_orbits.csv"
none = dir."/maintenance_uncontrolled.csv"
lib = dir."/maintenance_library.csv"
burns = dir."/maintenance_burns.csv"
set datafile separator ","
set terminal pngcairo size 1400,900 font ",10" noenhanced
set grid
set key outside right
set xlabel "time [days]"
# The bounds, from the first data row of the run's file.
stats run every ::1::1 using 6 nooutput name "HPMIN"
stats run every ::1::1 using 7 nooutput name "HPMAX"
stats run every ::1::1 using 8 nooutput name "RMAX"
stats run every ::1 using 1 nooutput name "T"
set xrange [0:T_max]
lib_exists = system("test -s '".lib."' && echo 1 || echo 0") + 0

set output dir."/plots/fig7_14_maintenance.png"
set multiplot layout 3,1 title "Orbit maintenance over DDS: perigee height and RAAN-drift deviation, with and without corrections"
set ylabel "perigee height [km]"
set yrange [HPMIN_min - 30:*]
if (lib_exists) {
  plot none every ::1 using 1:2 with lines lc rgb "#bbbbbb" title "no corrections", \
       lib every ::1 using 1:2 with lines dt 3 lc rgb "#ee6677" title "library loop (no DDS)", \
       run every ::1 using 1:2 with lines lw 2 lc rgb "#4477aa" title "closed loop over DDS", \
       HPMIN_min with lines dt 2 lc rgb "black" title "bounds", HPMAX_min with lines dt 2 lc rgb "black" notitle
} else {
  plot none every ::1 using 1:2 with lines lc rgb "#bbbbbb" title "no corrections", \
       run every ::1 using 1:2 with lines lw 2 lc rgb "#4477aa" title "closed loop over DDS", \
       HPMIN_min with lines dt 2 lc rgb "black" title "bounds", HPMAX_min with lines dt 2 lc rgb "black" notitle
}
set ylabel "RAAN-drift deviation [deg]"
set yrange [*:*]
if (lib_exists) {
  plot none every ::1 using 1:3 with lines lc rgb "#bbbbbb" title "no corrections", \
       lib every ::1 using 1:3 with lines dt 3 lc rgb "#ee6677" title "library loop (no DDS)", \
       run every ::1 using 1:3 with lines lw 2 lc rgb "#4477aa" title "closed loop over DDS", \
       RMAX_min with lines dt 2 lc rgb "black" title "bounds", -RMAX_min with lines dt 2 lc rgb "black" notitle
} else {
  plot none every ::1 using 1:3 with lines lc rgb "#bbbbbb" title "no corrections", \
       run every ::1 using 1:3 with lines lw 2 lc rgb "#4477aa" title "closed loop over DDS", \
       RMAX_min with lines dt 2 lc rgb "black" title "bounds", -RMAX_min with lines dt 2 lc rgb "black" notitle
}
set ylabel "burn dv [m/s]"
set yrange [*:*]
plot burns every ::1 using 1:3 with impulses lw 3 lc rgb "#228833" title "executed burns (from truth)"
unset multiplot
