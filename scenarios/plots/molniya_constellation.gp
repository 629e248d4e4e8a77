# The fleet's figure of scenarios/molniya_constellation.yaml: the perigee height of the four spacecraft over
# the year (from truth: DIR/<spacecraft>/maintenance_orbits.csv), their executed burns (DIR/<spacecraft>/
# maintenance_burns.csv) and the one antenna's contacts (DIR/contacts.csv: which spacecraft, when).
# Run by the launcher:
#   gnuplot -e "dir='RUN_DIR'" -e "spacecraft='m1 m2 m3 m4'" molniya_constellation.gp  -> RUN_DIR/plots/
if (!exists("dir")) dir = "."
if (!exists("spacecraft")) spacecraft = "m1"
set datafile separator ","
set terminal pngcairo size 1400,1000 font ",10" noenhanced
set grid
set key outside right
set xlabel "time [days]"
first = word(spacecraft, 1)
stats dir."/".first."/maintenance_orbits.csv" every ::1::1 using 6 nooutput name "HPMIN"
stats dir."/".first."/maintenance_orbits.csv" every ::1::1 using 7 nooutput name "HPMAX"
stats dir."/".first."/maintenance_orbits.csv" every ::1 using 1 nooutput name "T"
set xrange [0:T_max]
n = words(spacecraft)
set output dir."/plots/constellation_hp.png"
set multiplot layout 3,1 title "One antenna, four Molniya planes: perigee height, burns and contacts over the year"
set ylabel "perigee height [km]"
set yrange [HPMIN_min - 30:HPMAX_min + 30]
plot for [s in spacecraft] dir."/".s."/maintenance_orbits.csv" every ::1 using 1:2 with lines lw 2 title s, \
     HPMIN_min with lines dt 2 lc rgb "black" title "bounds", HPMAX_min with lines dt 2 lc rgb "black" notitle
set ylabel "burn dv [m/s]"
set yrange [*:*]
plot for [s in spacecraft] dir."/".s."/maintenance_burns.csv" every ::1 using 1:3 with impulses lw 3 title s." burns"
set ylabel "spacecraft served"
set yrange [0.5:n + 0.5]
set ytics 1
# contacts.csv: contact, spacecraft, start_s, end_s, outcome, ...; one bar per contact at the spacecraft's row.
plot for [i = 1:n] dir."/contacts.csv" every ::1 using ($3/86400):(strcol(2) eq word(spacecraft, i) ? i : 1/0):($3/86400):($4/86400):(i - 0.4):(i + 0.4) \
     with boxxyerror fs solid 0.6 noborder title word(spacecraft, i)." contacts"
unset multiplot
