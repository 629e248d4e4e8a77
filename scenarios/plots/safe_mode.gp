# Figures of paper 000 from DIR/safe_mode.csv (written by the safe_mode_evaluator node, from truth).
# Run by the launcher: gnuplot -e "dir='RUN_DIR'" safe_mode.gp  -> RUN_DIR/plots/*.png
if (!exists("dir")) dir = "."
csv = dir."/safe_mode.csv"
set datafile separator ","
set terminal pngcairo size 1200,500 font ",10"
set grid
T = 5947.4          # [s] nodal period of the 720 km SSO (J2)
set xlabel "orbit (t / nodal period)"
every = 10          # one row in 10 (rows are 1 s apart)

set output dir."/plots/fig1_phi_sp.png"
set title "Fig. 1: angle phi_s^p between the panel normal and the Sun over 15 orbits"
set ylabel "phi_s^p [deg]"
plot csv every every::1 using ($1/T):4 with lines lw 1 title "phi_s^p"

set output dir."/plots/fig2_alpha.png"
set title "Fig. 2: panel normal n^p: alpha_1^p (longitude from N x) and alpha_2^p (inclination to the equator)"
set ylabel "[deg]"
plot csv every every::1 using ($1/T):5 with lines title "alpha_1^p", \
     csv every every::1 using ($1/T):6 with lines title "alpha_2^p"

# Figures 3 and 5 show later orbits: a shorter run (a cut of the scenario) has no data there, and they are not made.
stats csv every ::1 using 1 nooutput
orbits = STATS_max / T   # how far the run went

if (orbits > 4) {
  set output dir."/plots/fig3_orbits5_15.png"
  set title "Fig. 3: oscillations from orbit 5 and the panel turn on orbit 7"
  set xrange [4:15]
  set ylabel "[deg]"
  plot csv every every::1 using ($1/T):4 with lines title "phi_s^p", \
       csv every every::1 using ($1/T):7 with lines lw 2 title "gamma"
  unset xrange
} else {
  print sprintf("fig3_orbits5_15.png not made: the run ends at orbit %.2f, the figure begins at orbit 4", orbits)
}

set output dir."/plots/fig4_torques.png"
set title "Fig. 4: magnetic torque M^m = L x B and gravity-gradient torque M^g (body axes)"
set ylabel "[N m]"
plot csv every every::1 using ($1/T):8 with lines title "M^m_x", csv every every::1 using ($1/T):9 with lines title "M^m_y", \
     csv every every::1 using ($1/T):10 with lines title "M^m_z", csv every every::1 using ($1/T):11 with lines title "M^g_x", \
     csv every every::1 using ($1/T):12 with lines title "M^g_y", csv every every::1 using ($1/T):13 with lines title "M^g_z"

if (orbits > 5) {
  set output dir."/plots/fig5_dipole_orbits6_7.png"
  set title "Fig. 5: magnetorquer dipole L on orbits 6 and 7"
  set xrange [5:7]
  set ylabel "[A m^2]"
  plot csv using ($1/T):14 with steps title "l_x", csv using ($1/T):15 with steps title "l_y", \
       csv using ($1/T):16 with steps title "l_z"
  unset xrange
} else {
  print sprintf("fig5_dipole_orbits6_7.png not made: the run ends at orbit %.2f, the figure begins at orbit 5", orbits)
}
