# safe_mode_sso: paper 000's reference case. A 1000 kg Earth-observation satellite on a Sun-synchronous
# 720 km orbit drops into the magnetorquer-only safe mode with its panel normal pointing away from the
# Sun (phi_sp = pi) and no rate; 15 orbits. Sensors: GNSS receiver with attitude (T_p = 1 s) and a
# magnetometer (T_q = 1 s); actuators: three magnetorquer rods (50 A m^2) and the solar-array stepper.
# Every node in its own process over DDS. docs/safe_mode.md explains the choices the paper leaves open.
scenario:
  name: safe_mode_sso
  description: paper 000 safe mode, SSO 720 km, phi_sp = pi at the start, 15 orbits
  epoch_utc: 2026-03-20T12:00:00Z   # the paper gives no date: the March equinox
  duration_s: 89200                 # 15 nodal periods of 5,947.4 s end at 89,211 s: the 16th node is not reached
  spacecraft_id: 1
  plots: [plots/safe_mode.gp]

runtime:
  mode: lockstep
  node_timeout_s: 10

dds:
  domain_id: 50
  discovery: peers

nodes:                              # execution order within a step: sensors after the plant, actuators after the FSW
  - name: plant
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
    kind: gnss
    process: gnss
    rate_hz: 1                      # T_p
    position_sigma_m: 5
    velocity_sigma_mps: 0.05
    attitude_sigma_arcsec: 10
    seed: 1001

  - name: magnetometer
    kind: magnetometer
    process: magnetometer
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
    kind: magnetorquer
    process: mtb
    rate_hz: 1
    max_dipole_Am2: 50
    power_at_max_W: 5

  - name: sad
    kind: solar_array_drive
    process: sad
    rate_hz: 1
    step_angle_deg: 0.1
    step_rate_hz: 10

  - name: evaluator
    kind: safe_mode_evaluator
    process: evaluator
    steady_from_orbit: 8
