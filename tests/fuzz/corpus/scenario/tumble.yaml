# tumble: the pipes. One spacecraft on a circular 720 km orbit, a torque-free rigid body tumbling,
# an emulated magnetometer at 1 Hz and a monitoring FSW node that consumes the measurements and
# publishes a status, for one orbit (5,940 s), every node in its own process over DDS.
scenario:
  name: tumble
  description: torque-free tumbling body, magnetometer at 1 Hz, FSW monitor, one orbit
  epoch_utc: 2026-03-20T12:00:00Z
  duration_s: 5940
  spacecraft_id: 1

runtime:
  mode: lockstep          # lockstep | paced
  node_timeout_s: 5       # a node silent this long (wall time) is lost

dds:
  domain_id: 42           # SATSIM_DOMAIN_ID overrides it
  discovery: peers        # peers (initial peers on 127.0.0.1) | server (Fast DDS discovery server)

nodes:                    # execution order within a step
  - name: plant
    kind: plant
    max_step_s: 1
    orbit:
      altitude_km: 720
      inclination_deg: 98.26
      raan_deg: 0
      true_anomaly_deg: 0
    attitude:
      inertia_diag_kgm2: [812, 587, 910]
      q_NB: [1, 0, 0, 0]
      w_NB_B_degps: [2.0, -1.0, 1.5]
    models:
      zonal_degree: 0       # point mass: 0; zonal harmonics up to J_n: 2..6
      gravity_gradient: false
      magnetic_torque: false

  - name: magnetometer
    kind: magnetometer
    process: devices
    rate_hz: 1
    noise_sigma_nT: 50
    bias_nT: [100, -50, 20]
    quantization_nT: 5
    range_nT: 100000
    seed: 20260320

  - name: fsw
    kind: fsw_monitor
    period_s: 1
    filter_time_constant_s: 0
