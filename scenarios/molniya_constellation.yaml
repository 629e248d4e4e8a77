# molniya_constellation: four Molniya spacecraft in planes 90 deg apart in RAAN (the layout of the real
# Molniya system), each with paper 002's orbit FSW and thrusters, served by one ground station: a site in
# the northern mid-latitudes with one antenna (docs/ground.md, "The ground station as a place").
# Each plane is phased half a revolution after the one before (apogee 6 h later, when the Earth has turned
# the 90 deg between the planes): the four follow one ground track, so each passes its northern apogee
# over the site once a day, 6 h after the one before, in view ~10 h — the antenna serves one at a time.
# Each spacecraft is planned from its own downlinked telemetry (heard only in its contacts); telecommands
# wait for its next contact. The contact evaluator checks the service against the truth.
# Every spacecraft is molniya_maintenance's but for its plane (RAAN) and phase (true anomaly).
scenario:
  name: molniya_constellation
  description: four Molniya planes 90 deg apart kept in their h_pi and RAAN-drift bounds for a year by one ground antenna
  epoch_utc: 2026-01-01T00:00:00Z
  duration_s: 31557600          # one Julian year
  fleet_plots: [plots/molniya_constellation.gp]

runtime:
  mode: lockstep
  node_timeout_s: 120           # the ground station plans four spacecraft in one step every 14 days

dds:
  domain_id: 58
  discovery: peers

spacecraft:
  - name: m1
    id: 1
    nodes:
      - name: plant
        kind: plant
        process: plant
        max_step_s: 3600
        mass_kg: 1500
        orbit:
          semi_major_axis_km: 26554
          eccentricity: 0.72
          inclination_deg: 63.4
          raan_deg: 0
          arg_perigee_deg: 270
          true_anomaly_deg: 0
        attitude:
          inertia_diag_kgm2: [1200, 1500, 900]
          q_NB: [1, 0, 0, 0]
        models:
          zonal_degree: 6
          sun: true
          moon: true
          ideal_attitude: true
          magnetic_torque: false
        write_truth_csv: true

      - name: gnss
        kind: gnss
        process: devices
        every_step: true

      - name: fsw
        kind: fsw_orbit
        telemetry_period_s: 3600
        aim_step_s: 60

      - name: thrusters
        kind: thruster
        process: devices
        every_step: true
        thrust_N: 1.0
        isp_s: 220
        min_on_time_s: 1
        propellant_kg: 150
        thrusters:
          - {direction_B: [0, 1, 0]}
          - {direction_B: [0, -1, 0]}
          - {direction_B: [0, 0, 1]}
          - {direction_B: [0, 0, -1]}

      - name: evaluator
        kind: maintenance_evaluator
        process: evaluators
        compare_with_library: false

  - name: m2
    id: 2
    like: m1
    set:
      plant.orbit.raan_deg: 90
      plant.orbit.true_anomaly_deg: 180
      gnss.seed: 2001

  - name: m3
    id: 3
    like: m1
    set:
      plant.orbit.raan_deg: 180
      gnss.seed: 3001

  - name: m4
    id: 4
    like: m1
    set:
      plant.orbit.raan_deg: 270
      plant.orbit.true_anomaly_deg: 180
      gnss.seed: 4001

nodes:                          # shared by the four: after every spacecraft's nodes in each step
  - name: ground
    kind: ground_station
    planner: paper
    cycle_days: 14
    contact_period_s: 3600      # the link is checked (and telemetry heard) every hour within a contact
    site:                       # Shchelkovo, near Moscow (the Molniya system's control centre region)
      latitude_deg: 55.9
      longitude_deg: 38.0
      height_m: 150
      elevation_mask_deg: 10
    schedule:
      min_contact_s: 3600       # a contact holds at least one hourly telemetry frame
      max_contact_s: 10800      # 3 h, then the antenna turns to a waiting spacecraft
      changeover_s: 300
      horizon_h: 24
      sample_s: 300             # the predicted trajectory, interpolated between samples
      uplink_margin_s: 3600
    maintenance:
      hp_min_km: 1000
      hp_max_km: 1120
      hp_margin_km: 10
      raan_dev_max_deg: 1.0
      max_burn_h: 4
      lead_time_days: 2
      horizon_days: 60
      settle_s: 600
      sun_xy_plane_max_deg: 30
      sun_y_margin_deg: 0
      planning_margin_deg: 0.5
      apogee_window_deg: 20
      perigee_window_deg: 10

  - name: contacts
    kind: contact_evaluator
    process: evaluators
