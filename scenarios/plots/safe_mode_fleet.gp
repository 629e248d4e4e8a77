# The fleet's figure of scenarios/safe_mode_fleet.yaml: phi_s^p of every spacecraft over the 15 orbits, from
# DIR/<spacecraft>/safe_mode.csv (each spacecraft's safe_mode_evaluator). Run by the launcher:
#   gnuplot -e "dir='RUN_DIR'" -e "spacecraft='sat1 sat2 ...'" safe_mode_fleet.gp  -> RUN_DIR/plots/
if (!exists("dir")) dir = "."
if (!exists("spacecraft")) spacecraft = "sat1"
set datafile separator ","
set terminal pngcairo size 1400,600 font ",10"
set grid
T = 5947.4          # [s] nodal period of the 720 km SSO (J2)
set xlabel "t / nodal period"
set ylabel "phi_s^p [deg]"
set yrange [0:180]
set key outside right
every = 20          # one row in 20 (rows are 1 s apart)
set output dir."/plots/fleet_phi_sp.png"
set title "phi_s^p, the angle between the panel normal and the Sun, of every spacecraft of the fleet"
plot for [s in spacecraft] dir."/".s."/safe_mode.csv" every every::1 using ($1/T):4 with lines lw 1 title s
