# safe_mode_fleet: eight spacecraft of paper 000 on the Sun-synchronous 720 km orbit in one run, spread along
# the orbit 45 deg apart, each entering the magnetorquer-only safe mode from its own attitude and rate, each with
# its own GNSS receiver, magnetometer, flight software, magnetorquers and solar-array drive. sat1 is exactly the
# spacecraft of scenarios/safe_mode_sso.yaml (orbit, attitude, seeds): its metrics and truth equal that run's.
# The other seven start at attitudes drawn uniformly over all rotations and at rates of 0.02..0.3 deg/s in
# random directions (Python's random.Random(2026): docs/scenario.md shows the draw); sensor seeds 1001 + 100 (n - 1).
# Processes (docs/scenario.md, "Several spacecraft"): one plant process integrates the eight plants, one hosts
# every spacecraft's sensors, one their actuators, one their evaluators, and each spacecraft's flight software
# runs in a process of its own (sat1_fsw .. sat8_fsw): 12 processes.
scenario:
  name: safe_mode_fleet
  description: paper 000 safe mode for eight spacecraft on the 720 km SSO, 15 orbits
  epoch_utc: 2026-03-20T12:00:00Z
  duration_s: 89200
  plots: [plots/safe_mode.gp]                # each spacecraft's paper figures, in DIR/<spacecraft>/plots/
  fleet_plots: [plots/safe_mode_fleet.gp]    # phi_s^p of the eight in one figure, DIR/plots/

runtime:
  mode: lockstep
  node_timeout_s: 10

dds:
  domain_id: 51
  discovery: peers

spacecraft:
  - name: sat1
    id: 1
    nodes:
      - name: plant
        process: plant
        kind: plant
        max_step_s: 1
        mass_kg: 1000
        orbit:
          altitude_km: 720
          inclination_deg: 98.26
          raan_deg: 157.5               # ascending node at 22:30 local time (descending node 10:30)
          true_anomaly_deg: 0           # start at the ascending node: orbit 1 starts at t = 0
        attitude:
          inertia_diag_kgm2: [812, 587, 910]   # with the panels parked (the paper's J)
          q_SB: [0, 0, 0, 1]            # body turned 180 deg about s3 from the Sun frame: b2 = -s, phi_sp = pi
          w_NB_B_degps: [0, 0, 0]
        panels: {Jx_kgm2: 16, Jy_kgm2: 8, Jz_kgm2: 10, angle_deg: 0}
        models:
          zonal_degree: 2
          gravity_gradient: true
          magnetic_torque: true
          magnetic_field: dipole        # the paper's tilted dipole (igrf13 is the upgrade)
          shadow: conical

      - name: gnss
        process: sensors
        kind: gnss
        rate_hz: 1                      # T_p
        position_sigma_m: 5
        velocity_sigma_mps: 0.05
        attitude_sigma_arcsec: 10
        seed: 1001

      - name: magnetometer
        process: sensors
        kind: magnetometer
        rate_hz: 1                      # T_q
        noise_sigma_nT: 50
        bias_nT: [30, -20, 10]
        quantization_nT: 5
        range_nT: 100000
        seed: 1002

      - name: fsw
        kind: fsw_safe_mode
        period_s: 1
        T_u_s: 16
        l_max_Am2: 50
        c_s: 0.7
        inertia_parked_kgm2: [812, 587, 910]
        panel_inertia_kgm2: [16, 8, 10]
        natural_frequency_radps: 0.0025 # law (7) designed from T_u and this prototype (docs/safe_mode.md)
        damping: 0.9
        third_pole_radps: 0.01
        retarget: sun                   # stage 2 measures the orbit means; the target stays on the Sun
        panel_reference: mean_sun       # gamma aims n^p at the orbit-mean Sun in body axes (the paper's aim)
        gravity_gradient_feedforward: false   # the paper's law; true is our improvement (docs/safe_mode.md)

      - name: mtb
        process: actuators
        kind: magnetorquer
        rate_hz: 1
        max_dipole_Am2: 50
        power_at_max_W: 5

      - name: sad
        process: actuators
        kind: solar_array_drive
        rate_hz: 1
        step_angle_deg: 0.1
        step_rate_hz: 10

      - name: evaluator
        process: evaluators
        kind: safe_mode_evaluator
        steady_from_orbit: 8

  - name: sat2
    id: 2
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 45
      plant.attitude.q_SB: [0.344185664, 0.014835035, 0.938434887, 0.025614722]
      plant.attitude.w_NB_B_degps: [0.04577, 0.03442, 0.05941]
      gnss.seed: 1101
      magnetometer.seed: 1102

  - name: sat3
    id: 3
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 90
      plant.attitude.q_SB: [0.161376780, -0.219771652, -0.592173766, -0.758279755]
      plant.attitude.w_NB_B_degps: [-0.02854, -0.23225, 0.02248]
      gnss.seed: 1201
      magnetometer.seed: 1202

  - name: sat4
    id: 4
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 135
      plant.attitude.q_SB: [0.054773598, -0.258090332, -0.427040305, 0.864884854]
      plant.attitude.w_NB_B_degps: [0.18584, 0.15519, 0.05680]
      gnss.seed: 1301
      magnetometer.seed: 1302

  - name: sat5
    id: 5
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 180
      plant.attitude.q_SB: [0.265624000, 0.681277136, -0.293609658, 0.615709934]
      plant.attitude.w_NB_B_degps: [0.02087, 0.08178, 0.03244]
      gnss.seed: 1401
      magnetometer.seed: 1402

  - name: sat6
    id: 6
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 225
      plant.attitude.q_SB: [0.336113614, -0.060895630, 0.127981929, -0.931096121]
      plant.attitude.w_NB_B_degps: [-0.00153, -0.00013, 0.04134]
      gnss.seed: 1501
      magnetometer.seed: 1502

  - name: sat7
    id: 7
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 270
      plant.attitude.q_SB: [0.152614915, 0.286842342, 0.759820307, -0.563119224]
      plant.attitude.w_NB_B_degps: [0.15438, -0.15154, -0.01848]
      gnss.seed: 1601
      magnetometer.seed: 1602

  - name: sat8
    id: 8
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 315
      plant.attitude.q_SB: [0.184984802, -0.100639791, -0.642221359, 0.737023732]
      plant.attitude.w_NB_B_degps: [-0.11183, 0.05947, -0.03593]
      gnss.seed: 1701
      magnetometer.seed: 1702
