# A Zenoh router and a netsim service that connects to it (README: "Deployment"), and a
# Dask scheduler with workers for sweeps (docs/sweeps.md).
#   docker-compose up                          # router on localhost:7447 (REST on :8000),
#                                              # Dask scheduler on localhost:8786
#   netsim watch --connect tcp/127.0.0.1:7447 tiny
#   docker-compose run --rm sweep              # the Direttissima N-1 sweep on the workers
# Ports are published on 127.0.0.1 only; results land in the netsim-results volume.
services:
  zenoh:
    image: eclipse/zenoh:1.10.2  # pinned: the version of the eclipse-zenoh Python package
    command: ["-c", "/etc/zenoh/zenohd.json5"]
    volumes:
      - ./deploy/zenohd.json5:/etc/zenoh/zenohd.json5:ro
    ports:
      - "127.0.0.1:7447:7447"
      - "127.0.0.1:8000:8000"
    restart: unless-stopped

  netsim:
    build: .
    depends_on:
      - zenoh
    command:
      - serve
      - timetables/tiny.yaml
      - --quiet
      - --connect
      - tcp/zenoh:7447
      - --realtime
      - "10"
      - --out
      - /results/tiny
    volumes:
      - netsim-results:/results
      - netsim-cache:/cache
    stop_signal: SIGTERM
    stop_grace_period: 10s

  dask-scheduler:
    build: .
    # listens inside the compose network; published on the host's loopback only
    entrypoint: ["dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--no-dashboard"]
    ports:
      - "127.0.0.1:8786:8786"
    restart: unless-stopped

  dask-worker:
    build: .
    depends_on:
      - dask-scheduler
    # one thread per worker process: libsumo holds one simulation per process
    entrypoint: ["dask", "worker", "tcp://dask-scheduler:8786", "--nworkers", "2",
                 "--nthreads", "1", "--no-dashboard"]
    volumes:
      - netsim-results:/results
      - netsim-cache:/cache
    restart: unless-stopped

  sweep:
    build: .
    profiles: ["sweep"]  # only with `docker-compose run sweep`
    depends_on:
      - dask-worker
    command:
      - sweep
      - timetables/sweeps/direttissima-n-1.yaml
      - --scheduler
      - tcp://dask-scheduler:8786
      - --out
      - /results/n-1
    volumes:
      - netsim-results:/results
      - netsim-cache:/cache

volumes:
  netsim-results:
  netsim-cache:
