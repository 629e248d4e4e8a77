# satsim in containers with plain docker-compose (docs/docker.md). One service per process of a scenario
# whose processes are named plant, devices, fsw (scenarios/tumble.yaml; the ground station joins with
# `--profile ground`), a Fast DDS discovery server and the recorder.
#
#   docker/build-images.sh                         # satsim-base:bookworm (mmdebstrap) and satsim:latest
#   SATSIM_OUT=$PWD/out/compose docker-compose -f docker/compose.yaml up --abort-on-container-exit --exit-code-from run
#
# `run` is the verdict (`satsim verdict`): it waits for every process's status file in SATSIM_OUT/status/ and
# the recorder's, writes summary.json and exits 0 only when the run is complete. The other services linger
# when they have finished (SATSIM_LINGER=1), so the first container to exit is `run`, with the run's verdict;
# compose then stops the rest. A container that ends early (a crash) makes compose stop `run`, which says so.
#
# Variables: SATSIM_SCENARIO (default /opt/satsim/scenarios/tumble.yaml: the image's copy; a scenario of
# your own: mount its folder with SATSIM_SCENARIO_DIR and name it there), SATSIM_OUT (the output folder,
# created), SATSIM_DOMAIN_ID (default 42). `satsim run SCENARIO --docker --out DIR` runs any scenario this
# way (a container per scenario process) and writes summary.json as a native run does.
#
# DDS: the image's profile (docker/satsim_profiles_docker.xml) is UDP on the container's interfaces only,
# no shared memory and no data-sharing between containers (each has its own ipc namespace), discovery
# through the `discovery` service only (no multicast). The network is internal: no route off the host.
version: "3.7"

x-node: &node
  image: satsim:latest
  init: true
  networks: [satsim]
  depends_on: [run, discovery, recorder]
  volumes:
    - ${SATSIM_OUT:-../out/compose}:/out
    - ${SATSIM_SCENARIO_DIR:-../scenarios}:/scenarios:ro
  environment: &env
    SATSIM_DISCOVERY_SERVER: discovery:11811
    SATSIM_DOMAIN_ID: ${SATSIM_DOMAIN_ID:-42}
    SATSIM_RUN_ID: ${SATSIM_RUN_ID:-compose}   # the run's DDS partition (the network is the project's own anyway)
    SATSIM_RECORDERS: "1"          # every writer waits for the recorder too
    SATSIM_RECORD_TAP: "1"         # ... which reads every process's tap (lockstep scenarios, docs/recording.md)
    SATSIM_LINGER: "1"             # a finished process stays until compose stops it (after the verdict)

services:
  run:
    image: satsim:latest
    init: true
    network_mode: none             # it reads files only
    volumes:
      - ${SATSIM_OUT:-../out/compose}:/out
      - ${SATSIM_SCENARIO_DIR:-../scenarios}:/scenarios:ro
    environment:
      SATSIM_RUN_ID: ${SATSIM_RUN_ID:-compose}
    command: ["satsim", "verdict", "${SATSIM_SCENARIO:-/opt/satsim/scenarios/tumble.yaml}", "--out", "/out"]

  discovery:
    image: satsim:latest
    init: true
    networks: [satsim]
    command: ["fast-discovery-server", "-i", "0", "-p", "11811"]

  recorder:
    <<: *node
    depends_on: [run, discovery]
    command: ["satsim-record", "--scenario", "${SATSIM_SCENARIO:-/opt/satsim/scenarios/tumble.yaml}", "--out", "/out/record.db",
              "--taps", "--until-done", "--status", "/out/status/recorder.json"]

  plant:
    <<: *node
    command: ["satsim-plant", "--scenario", "${SATSIM_SCENARIO:-/opt/satsim/scenarios/tumble.yaml}", "--process", "plant", "--out", "/out"]

  devices:
    <<: *node
    command: ["satsim-devices", "--scenario", "${SATSIM_SCENARIO:-/opt/satsim/scenarios/tumble.yaml}", "--process", "devices", "--out", "/out"]

  fsw:
    <<: *node
    command: ["satsim-fsw", "--scenario", "${SATSIM_SCENARIO:-/opt/satsim/scenarios/tumble.yaml}", "--process", "fsw", "--out", "/out"]

  ground:
    <<: *node
    profiles: [ground]
    command: ["satsim-ground", "--scenario", "${SATSIM_SCENARIO:-/opt/satsim/scenarios/tumble.yaml}", "--process", "ground", "--out", "/out"]

networks:
  satsim:
    internal: true
