# molniya_ops: paper 002's spacecraft flown by a person at a ground system (issue 22, docs/ground-link.md).
# The plant, GNSS receiver, thrusters and orbit FSW of molniya_maintenance, no planner: a CCSDS/PUS-C
# ground link on 127.0.0.1 (TC in on UDP 10025, TM out to UDP 10015) is the spacecraft's radio. Paced at
# 60x real time (a revolution of 12 h in 12 minutes), so that a person at YAMCS or OpenC3 COSMOS, or
# `satsim-ground tm` and `satsim-ground uplink PLAN --ccsds`, sees the answers as they come. The link's
# antenna is a place (Shchelkovo, molniya_constellation's site): the link is up only while the spacecraft is
# above its 10 deg mask in the plant's truth. The run starts at apogee over it (RAAN and phase chosen so,
# elevation 81 deg), in contact for 5.5 h, so that a ground system gets its first answers at once; then one
# contact of ~6 h and one of ~11 h a day (a two-body estimate of the site's elevation, not a measured figure). Out of contact TM is stored on board and TCs wait for the next one.
scenario:
  name: molniya_ops
  description: Molniya spacecraft on a CCSDS/PUS-C ground link for a ground system, paced at 60x real time
  epoch_utc: 2026-01-01T00:00:00Z
  duration_s: 604800            # a week
  spacecraft_id: 1

runtime:
  mode: paced
  pace: 60                      # sim seconds per wall second
  paced_step_s: 1
  node_timeout_s: 10

dds:
  domain_id: 59
  discovery: peers

nodes:
  - name: plant
    kind: plant
    max_step_s: 3600
    mass_kg: 1500
    orbit:
      semi_major_axis_km: 26554
      eccentricity: 0.72
      inclination_deg: 63.4
      raan_deg: 50                # apogee over the site at the epoch (molniya_maintenance's plane: 0)
      arg_perigee_deg: 270
      true_anomaly_deg: 180       # at apogee (molniya_maintenance: at perigee)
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
    rate_hz: 1

  - name: fsw
    kind: fsw_orbit
    telemetry_period_s: 60        # the housekeeping the link reports comes from this telemetry
    aim_step_s: 60
    command_poll_s: 1             # paced: looks at the telecommands every second (else only at its own times)

  - name: thrusters
    kind: thruster
    process: devices
    rate_hz: 1
    thrust_N: 1.0
    isp_s: 220
    min_on_time_s: 1
    propellant_kg: 150
    thrusters:
      - {direction_B: [0, 1, 0]}
      - {direction_B: [0, -1, 0]}
      - {direction_B: [0, 0, 1]}
      - {direction_B: [0, 0, -1]}

  - name: link
    kind: ccsds_link
    process: ground
    apid: 100
    tc_port: 10025
    tm_port: 10015
    poll_period_s: 1
    immediate_lead_s: 5           # > the FSW's command poll and the paced jitter: executed 5 s after it came
    release_lead_s: 5             # an activity goes to the FSW's queue 5 s before its time (the FSW polls every 1 s)
    hk_period_s: 60
    site:                         # Shchelkovo, near Moscow (molniya_constellation's ground station)
      latitude_deg: 55.9
      longitude_deg: 38.0
      height_m: 150
      elevation_mask_deg: 10
