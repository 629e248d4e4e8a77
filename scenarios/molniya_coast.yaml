# molniya_coast: paper 002's Molniya-type orbit coasting without corrections (the baseline of the
# orbit-maintenance scenario, issue 7). Lockstep with long steps: the plant integrates an hour per step.
# `satsim-ground allowed scenarios/molniya_coast.yaml --years 7` gives the paper's figure 6 for this orbit.
scenario:
  name: molniya_coast
  description: Molniya orbit, J2..J6 + Sun + Moon, no corrections, one year in 1 h steps
  epoch_utc: 2026-01-01T00:00:00Z
  duration_s: 31557600          # one Julian year
  spacecraft_id: 1

runtime:
  mode: lockstep
  node_timeout_s: 30

dds:
  domain_id: 55
  discovery: peers

nodes:
  - name: plant
    kind: plant
    max_step_s: 3600
    mass_kg: 1500
    orbit:
      semi_major_axis_km: 26554     # 11.97 h: two revolutions per sidereal day
      eccentricity: 0.72            # perigee height ~1,057 km, apogee ~39,295 km
      inclination_deg: 63.4         # critical inclination: J2 leaves the argument of perigee in place
      raan_deg: 0
      arg_perigee_deg: 270          # apogee over the northern hemisphere
      true_anomaly_deg: 0
    attitude:
      inertia_diag_kgm2: [1200, 1500, 900]
      q_NB: [1, 0, 0, 0]
      w_NB_B_degps: [0, 0, 0]
    models:
      zonal_degree: 6
      sun: true
      moon: true
      gravity_gradient: false
