# The swarm as separate services of one image (docker compose -f docker/compose.yaml up),
# with DDS Security on: make the deployment once, on the host, before the first `up`:
#   scripts/apiary-security.sh create docker/security --uavs 1,2,3,4,5 --workers worker1,worker2
# Every service mounts it read-only and uses its own identity (APIARY_SECURITY_DIR); see
# docs/security.md for rotating it. The containers share a bridge network: the processes
# use Fast DDS's default transports (--network default) on domain 42. Each worker is its
# own service because its identity names it (issue more with `apiary-security.sh issue`).
# One simulated clock for the swarm (docs/closed-loop.md): set its epoch a little ahead, when
# every UAV is at its scenario start state, e.g.
#   APIARY_SIM_EPOCH=$(( $(date +%s) + 30 )) docker compose -f docker/compose.yaml up
x-apiary: &apiary
  image: apiary
  build: {context: .., dockerfile: docker/Dockerfile}
  working_dir: /opt/apiary
  volumes: ["./security:/security:ro"]
services:
  planner:
    <<: *apiary
    environment: {APIARY_SECURITY_DIR: /security/planner}
    command: apiary-planner --scenario config/scenarios/paper_v5.yaml --network default --domain 42 --min-workers 2 --progress never --sim-epoch ${APIARY_SIM_EPOCH:?set APIARY_SIM_EPOCH, see the comment at the top}
    depends_on: [worker1, worker2, agent1, agent2, agent3, agent4, agent5]
  worker1:
    <<: *apiary
    environment: {APIARY_SECURITY_DIR: /security/worker-worker1}
    command: apiary-worker --name worker1 --network default --domain 42
  worker2:
    <<: *apiary
    environment: {APIARY_SECURITY_DIR: /security/worker-worker2}
    command: apiary-worker --name worker2 --network default --domain 42
  agent1: {<<: *apiary, environment: {APIARY_SECURITY_DIR: /security/agent1}, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 1 --network default --domain 42 --sim-epoch ${APIARY_SIM_EPOCH:?} --start-sim-s 0}
  agent2: {<<: *apiary, environment: {APIARY_SECURITY_DIR: /security/agent2}, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 2 --network default --domain 42 --sim-epoch ${APIARY_SIM_EPOCH:?} --start-sim-s 0}
  agent3: {<<: *apiary, environment: {APIARY_SECURITY_DIR: /security/agent3}, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 3 --network default --domain 42 --sim-epoch ${APIARY_SIM_EPOCH:?} --start-sim-s 0}
  agent4: {<<: *apiary, environment: {APIARY_SECURITY_DIR: /security/agent4}, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 4 --network default --domain 42 --sim-epoch ${APIARY_SIM_EPOCH:?} --start-sim-s 0}
  agent5: {<<: *apiary, environment: {APIARY_SECURITY_DIR: /security/agent5}, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 5 --network default --domain 42 --sim-epoch ${APIARY_SIM_EPOCH:?} --start-sim-s 0}
  station:
    <<: *apiary
    environment: {APIARY_SECURITY_DIR: /security/station}
    command: apiary-station --network default --domain 42 watch
