# cmg_roll30: paper 001's reference case. An agile satellite (J = diag(52, 67, 64) kg m^2) with four
# single-gimbal CMGs in two coplanar pairs (h0 = 5 N m s each) rolls 30 deg in 10 s from rest in the
# orbital frame L (Q0 = {1, 0, 0, 0}, w0 = {0, 0.001, 0} rad/s); the steering law with null motion drives
# the cluster to the optimal configuration (Delta0, Psi0) by the end. Every node in its own process.
scenario:
  name: cmg_roll30
  description: paper 001 roll 30 deg in 10 s with the minimally redundant 4-CMG cluster
  epoch_utc: 2026-03-20T12:00:00Z
  duration_s: 30
  spacecraft_id: 1
  plots: [plots/cmg_slew.gp]

runtime:
  mode: lockstep
  node_timeout_s: 10

dds:
  domain_id: 51
  discovery: peers

nodes:
  - name: plant
    kind: plant
    max_step_s: 0.05
    mass_kg: 500
    orbit:
      altitude_km: 985            # mean motion 0.0010 rad/s: the paper's w0 is the orbital rate
      inclination_deg: 97.9
    attitude:
      inertia_diag_kgm2: [52, 67, 64]
      q_LB: [1, 0, 0, 0]          # Q0: body axes on the orbital frame L (docs/frames.md)
      w_NB_B_degps: [0, 0.0572958, 0]   # w0 = {0, 0.001, 0} rad/s
    cmgs:
      h0_Nms: 5
      layout: two_pair_coplanar
      gimbal_angles_deg: [-60, 60, 60, -60]   # H = 0, Delta = 2 (not the optimum: null motion gets there)
    models:
      zonal_degree: 2
      gravity_gradient: true
      magnetic_torque: false

  - name: gnss
    kind: gnss
    process: gnss
    rate_hz: 1
    position_sigma_m: 5
    velocity_sigma_mps: 0.05
    seed: 2001

  - name: attitude
    kind: attitude_sensor
    process: attitude
    rate_hz: 20
    attitude_sigma_arcsec: 1
    rate_sigma_degps: 0.0001
    seed: 2002

  - name: fsw
    kind: fsw_cmg_slew
    period_s: 0.05
    inertia_diag_kgm2: [52, 67, 64]
    h0_Nms: 5
    target_q_LB: [0.9659258, 0.2588190, 0, 0]   # 30 deg about x
    slew_start_s: 1
    slew_duration_s: 10
    max_slew_rate_degps: 7
    max_slew_accel_degps2: 3
    bandwidth_radps: 1.5
    damping: 0.9
    steering: null_motion
    k_null_per_s: 1.0
    max_gimbal_rate_degps: 60

  - name: cmg
    kind: cmg
    process: cmg
    rate_hz: 20
    count: 4
    h0_Nms: 5
    max_rate_degps: 60
    max_accel_degps2: 600
    angle_quantization_deg: 0.001

  - name: evaluator
    kind: cmg_slew_evaluator
    process: evaluator
    period_s: 0.05
    target_q_LB: [0.9659258, 0.2588190, 0, 0]
    slew_start_s: 1
    settle_arcmin: 1
    settle_rate_degps: 0.01
