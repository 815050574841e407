# Several boxes joined over Zenoh: one gateway, one worker per GPU box.
# On the gateway box:       docker compose -f docker/compose.multi.yml up --build gateway
# On each GPU box:          GATEWAY_HOST=<gateway address> WORKER_ID=box2 \
#                             docker compose -f docker/compose.multi.yml up --build worker
# The gateway listens for Zenoh peers on 7447; workers connect to it and announce themselves with
# a liveliness token, and the gateway places each new session on the least-loaded live worker.
services:
  gateway:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: weldsph
    command: ["weldsph", "gateway", "--host", "0.0.0.0", "--allow-external"]
    ports:
      - "8000:8000"
      - "7447:7447"
    environment:
      WELDSPH_GATEWAY_LISTEN: tcp/0.0.0.0:7447
    volumes:
      - weldsph-data:/data
  worker:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: weldsph
    command: ["weldsph", "worker"]
    environment:
      WELDSPH_WORKER_CONNECT: tcp/${GATEWAY_HOST:-gateway}:7447
      WELDSPH_WORKER_ID: ${WORKER_ID:-worker-1}
      WELDSPH_BACKEND: cuda
    deploy:
      resources:
        reservations:
          devices:
            - driver: nvidia
              count: all
              capabilities: [gpu]
volumes:
  weldsph-data:
