# Trompe with docker compose (or podman-compose): the service on 127.0.0.1:8080, and a batch
# renderer that writes into a volume.
#   docker compose -f docker/compose.yaml up -d trompe             the service
#   docker compose -f docker/compose.yaml run --rm batch            renders the image's examples into ./out
# The image is docker/Dockerfile's default (`full`); build it with `docker compose build` or buildah
# (README, "Container").
name: trompe
services:
  trompe:
    build: {context: .., dockerfile: docker/Dockerfile}
    image: trompe:0.2.0
    command: ["serve", "--host", "0.0.0.0", "--port", "8080", "--drain-grace-ms", "5000"]
    ports: ["127.0.0.1:8080:8080"]
    # Workers follow the CPU limit, the render budget the memory limit
    # (the service reads its cgroup and prints both at start).
    cpus: 2
    mem_limit: 2g
    pids_limit: 256
    read_only: true
    tmpfs: ["/tmp:size=64m"]
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    stop_signal: SIGTERM
    stop_grace_period: 45s   # the drain: 5 s listening, then in-flight renders (each at most 30 s)
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /readyz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200 '"]
      interval: 10s
      timeout: 3s
      start_period: 10s
      retries: 3
  batch:
    image: trompe:0.2.0
    profiles: [batch]
    # The examples shipped in the image, rendered into the volume; owned by the calling user
    # when UID/GID are exported (UID=$(id -u) GID=$(id -g) docker compose run --rm batch).
    user: "${UID:-10001}:${GID:-10001}"
    entrypoint: ["/bin/sh", "-c"]
    command: ["exec trompe render /usr/share/trompe/examples/*.json -o /out/"]
    volumes: ["../out:/out"]
    cpus: 2
    mem_limit: 2g
    read_only: true
    tmpfs: ["/tmp:size=64m"]
    cap_drop: [ALL]
