# palletdockd with Prometheus (scrape + alert rules) and Grafana (provisioned
# datasource and dashboard). From the repository root:
#   docker compose -f deploy/docker-compose.yml up --build
# Ports are published on loopback only: the image's config serves plaintext
# (allow_insecure_plaintext, inside the container's network). Set
# PALLETDOCK_BIND=0.0.0.0 to reach it from trucks on a trusted network, or
# better serve TLS: mount the PEM files and append
# --tls-cert ... --tls-key ... [--tls-client-ca ...] to the command below.
name: palletdock

services:
  palletdockd:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: palletdock:0.1.0
    command: ["--config", "/etc/palletdock/config.json"]
    ports:
      - "${PALLETDOCK_BIND:-127.0.0.1}:50051:50051"
    expose:
      - "9464"
    # Longer than the config's drain_seconds (20) so that docker stop lets
    # in-flight calls and Dock streams finish before SIGKILL.
    stop_grace_period: 25s
    restart: unless-stopped
    read_only: true
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]

  prometheus:
    image: prom/prometheus:v2.53.0
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=15d
    volumes:
      - ./prometheus:/etc/prometheus:ro
      - prometheus-data:/prometheus
    ports:
      - "127.0.0.1:9090:9090"
    depends_on:
      palletdockd:
        condition: service_healthy
    restart: unless-stopped

  grafana:
    image: grafana/grafana:10.4.2
    environment:
      GF_SECURITY_ADMIN_PASSWORD: "${GRAFANA_ADMIN_PASSWORD:?set GRAFANA_ADMIN_PASSWORD}"
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /var/lib/grafana/dashboards/palletdock.json
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
      - grafana-data:/var/lib/grafana
    ports:
      - "127.0.0.1:3000:3000"
    depends_on:
      - prometheus
    restart: unless-stopped

volumes:
  prometheus-data:
  grafana-data:
