# A Zenoh router and a netsim service that connects to it (README: "Deployment").
#   docker-compose up            # router on localhost:7447 (REST on localhost:8000)
#   netsim watch --connect tcp/127.0.0.1:7447 tiny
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

volumes:
  netsim-results:
  netsim-cache:
