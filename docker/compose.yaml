# A distributed run with every process in a container of its own: a world, a monitor and four
# planners (a 4-drone head-on scenario) on DDS domain 0, over the bridge network below with the
# multi-host profile docker/compose-profile.xml (initial peers: the world and the monitor, at the
# fixed addresses given here). The resolved config and the outputs live in the volume `run`.
#   docker compose -f docker/compose.yaml up --build
#   docker compose -f docker/compose.yaml run --rm setup cat /run/dronegame/summary.json
#   docker compose -f docker/compose.yaml ps -a --format '{{.Service}} {{.ExitCode}}'   # up exits 0 whatever the run did
#   docker compose -f docker/compose.yaml down -v   # removes the volume: the next up may run again
# A volume that holds an earlier run is refused by setup (the run would write over it in place).
# Checked by tests/docker_compose_test.py (no Docker engine runs on the CI machines).
name: dronegame

x-dronegame: &dronegame
  image: dronegame:latest
  # (the image the setup service builds: never pulled from a registry, where no such image is ours)
  pull_policy: never
  # The run's identity every member checks (docs/distributed.md, "Several hosts"): override it
  # per run, DRONEGAME_RUN_ID=... docker compose ... up, when runs could share a network.
  environment:
    DRONEGAME_RUN_ID: ${DRONEGAME_RUN_ID:-compose}
  volumes:
    - run:/run/dronegame
  depends_on:
    setup:
      condition: service_completed_successfully

services:
  setup:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: dronegame:latest
    # (built here, never pulled: without it Compose pulls a missing image before it builds)
    pull_policy: build
    volumes:
      - run:/run/dronegame
    # The one resolved config every process reads (dronegame check prints it).
    # A volume holding an earlier run is refused: the monitor would write over its files in place
    # and leave those only it wrote (copy them out, then `down -v`).
    command: ["sh", "-c", "if [ -e /run/dronegame/summary.json ]; then echo 'setup: the volume run holds an earlier run (/run/dronegame/summary.json): copy it out, then docker compose -f docker/compose.yaml down -v' >&2; exit 2; fi; dronegame check configs/headon.yaml --set scenario.drones=4 --set sim.duration_s=20 --set swarm.drones_per_process=1 > /run/dronegame/config.yaml"]
    networks: [dds]

  world:
    <<: *dronegame
    command: ["dronegame-world", "--config", "/run/dronegame/config.yaml", "--domain", "0",
              "--profile", "/src/docker/compose-profile.xml"]
    networks:
      dds:
        ipv4_address: 172.28.0.10

  monitor:
    <<: *dronegame
    command: ["dronegame-monitor", "--config", "/run/dronegame/config.yaml", "--domain", "0",
              "--profile", "/src/docker/compose-profile.xml", "--out", "/run/dronegame"]
    networks:
      dds:
        ipv4_address: 172.28.0.11

  planner-0:
    <<: *dronegame
    command: ["dronegame-planner", "--config", "/run/dronegame/config.yaml", "--domain", "0",
              "--profile", "/src/docker/compose-profile.xml", "--process", "0"]
    networks: [dds]

  planner-1:
    <<: *dronegame
    command: ["dronegame-planner", "--config", "/run/dronegame/config.yaml", "--domain", "0",
              "--profile", "/src/docker/compose-profile.xml", "--process", "1"]
    networks: [dds]

  planner-2:
    <<: *dronegame
    command: ["dronegame-planner", "--config", "/run/dronegame/config.yaml", "--domain", "0",
              "--profile", "/src/docker/compose-profile.xml", "--process", "2"]
    networks: [dds]

  planner-3:
    <<: *dronegame
    command: ["dronegame-planner", "--config", "/run/dronegame/config.yaml", "--domain", "0",
              "--profile", "/src/docker/compose-profile.xml", "--process", "3"]
    networks: [dds]

networks:
  dds:
    driver: bridge
    ipam:
      config:
        - subnet: 172.28.0.0/24
          # (addresses given to the other containers: the world's .10 and the monitor's .11 are
          # kept out of them)
          ip_range: 172.28.0.128/25

volumes:
  run:
