# The swarm as separate services of one image (docker compose -f docker/compose.yaml up).
# The containers share a bridge network: the processes use Fast DDS's default transports
# (--network default) on domain 42. Scale the workers with --scale worker=N.
x-apiary: &apiary
  image: apiary
  build: {context: .., dockerfile: docker/Dockerfile}
  working_dir: /opt/apiary
services:
  planner:
    <<: *apiary
    command: apiary-planner --scenario config/scenarios/paper_v5.yaml --network default --domain 42 --min-workers 2 --progress never
    depends_on: [worker, agent1, agent2, agent3, agent4, agent5]
  worker:
    <<: *apiary
    command: apiary-worker --network default --domain 42
    deploy: {replicas: 2}
  agent1: {<<: *apiary, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 1 --network default --domain 42}
  agent2: {<<: *apiary, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 2 --network default --domain 42}
  agent3: {<<: *apiary, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 3 --network default --domain 42}
  agent4: {<<: *apiary, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 4 --network default --domain 42}
  agent5: {<<: *apiary, command: apiary-agent --scenario config/scenarios/paper_v5.yaml --uav 5 --network default --domain 42}
  station:
    <<: *apiary
    command: apiary-station --network default --domain 42 watch
