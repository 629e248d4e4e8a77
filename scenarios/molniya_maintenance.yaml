# molniya_maintenance: paper 002's orbit maintenance, the loop closed over DDS (issue 7, docs/ground.md).
# Every process separate: the plant (orbit with J2..J6 + Sun + Moon, ideal attitude), the GNSS receiver and
# the thruster set, the orbit FSW (telecommand queue, burns), the ground station (the paper's planner every
# 14 days from the downlinked orbit, uplink, ACKs) and the truth-side evaluator.
# Lockstep with long steps: the plant asks for an hour, the FSW for a minute only while it holds a burn
# attitude (re-aiming it), the telecommands' tagged times and the burns' ends are steps of their own.
# The values the paper does not give (bounds, thrust, Isp, mass): docs/ground.md says which and why.
scenario:
  name: molniya_maintenance
  description: Molniya orbit kept in its perigee-height band and RAAN-drift bound for a year, closed loop over DDS
  epoch_utc: 2026-01-01T00:00:00Z
  duration_s: 31557600          # one Julian year
  spacecraft_id: 1
  plots: [plots/molniya_maintenance.gp]

runtime:
  mode: lockstep
  node_timeout_s: 60            # the evaluator's last step runs the library's year (tens of seconds)

dds:
  domain_id: 57
  discovery: peers

nodes:                          # order within a step: sensor after the plant, thrusters after the FSW
  - name: plant
    kind: plant
    max_step_s: 3600
    mass_kg: 1500
    orbit:
      semi_major_axis_km: 26554     # 11.97 h: two revolutions per sidereal day
      eccentricity: 0.72            # perigee height ~1,057 km, apogee ~39,295 km
      inclination_deg: 63.4         # critical inclination
      raan_deg: 0
      arg_perigee_deg: 270          # apogee over the northern hemisphere
      true_anomaly_deg: 0
    attitude:
      inertia_diag_kgm2: [1200, 1500, 900]
      q_NB: [1, 0, 0, 0]
    models:
      zonal_degree: 6
      sun: true
      moon: true
      ideal_attitude: true          # the body takes the FSW's attitude commands (paper 002 needs only the thrust direction)
      magnetic_torque: false
    write_truth_csv: true

  - name: gnss
    kind: gnss
    process: devices
    every_step: true                # a fix at every step (hours in coasts, a minute during burns)

  - name: fsw
    kind: fsw_orbit
    telemetry_period_s: 3600
    aim_step_s: 60

  - name: thrusters
    kind: thruster
    process: devices
    every_step: true                # a command takes effect at the step it is written at
    thrust_N: 1.0
    isp_s: 220                      # hydrazine monopropellant
    min_on_time_s: 1
    propellant_kg: 150
    thrusters:                      # along both directions of body Y and body Z (paper 002's four attitudes)
      - {direction_B: [0, 1, 0]}
      - {direction_B: [0, -1, 0]}
      - {direction_B: [0, 0, 1]}
      - {direction_B: [0, 0, -1]}

  - name: ground
    kind: ground_station
    planner: paper                  # paper | naive | none
    cycle_days: 14
    contact_period_s: 3600
    maintenance:
      hp_min_km: 1000
      hp_max_km: 1120
      hp_margin_km: 10
      raan_dev_max_deg: 1.0
      max_burn_h: 4
      lead_time_days: 2
      horizon_days: 60
      settle_s: 600
      sun_xy_plane_max_deg: 30      # paper 002: the Sun at most 30 deg from the body X-Y plane
      sun_y_margin_deg: 0           # ... and at most 90 deg from body +Y
      planning_margin_deg: 0.5
      apogee_window_deg: 20
      perigee_window_deg: 10

  - name: evaluator
    kind: maintenance_evaluator
    compare_with_library: true
