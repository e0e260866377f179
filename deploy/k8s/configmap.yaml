# Server configuration (palletdock.v1.ServerConfig, see `palletdockd --help`)
# and the fleet's pallet model files. workers matches the container's CPU
# limit: palletdockd's default (one per core) would see the node's cores.
# drain_seconds must stay below the Deployment's terminationGracePeriodSeconds.
# allow_insecure_plaintext: the kubelet's native gRPC probes (deployment.yaml)
# speak plaintext only, so the pod serves plaintext on the cluster network
# (put a NetworkPolicy or a mesh's mTLS in front). For TLS from palletdockd
# itself, mount a kubernetes.io/tls Secret and set "tls": {"cert_file",
# "key_file", "client_ca_file"} to its files, drop allow_insecure_plaintext,
# and turn the probes into exec probes running palletdock-health-probe
# --tls-ca FILE --tls-cert FILE --tls-key FILE 127.0.0.1:50051.
# limits: the memory-bound ones spelled out so that their sum stays under the
# Deployment's 1Gi limit (about 70 MiB for the server, 64 MiB of distance
# fields, 256 MiB of decoded Dock images, 200 streams x 1 MiB image messages
# in transit, Localize messages of up to 8 MiB for the 2 running and 8
# queued calls); raise them only together with the memory limit.
# connections.max_connection_age: clients of the headless Service reconnect
# (and re-resolve onto new pods) every 5 minutes; streams get the grace.
apiVersion: v1
kind: ConfigMap
metadata:
  name: palletdock-config
  labels:
    app.kubernetes.io/name: palletdock
data:
  config.json: |
    {
      "listen": "0.0.0.0:50051",
      "metrics": "0.0.0.0:9464",
      "metrics_hosts": "palletdock,palletdock.palletdock,palletdock.palletdock.svc,palletdock.palletdock.svc.cluster.local",
      "workers": 2,
      "queue_capacity": 8,
      "drain_seconds": 20,
      "allow_insecure_plaintext": true,
      "connections": {
        "max_connection_age": 300,
        "max_connection_age_grace": 120
      },
      "limits": {
        "max_streams": 200,
        "max_message_bytes": 8388608,
        "max_stream_image_bytes": 1048576,
        "max_session_image_bytes": 33554432,
        "max_image_memory_bytes": 268435456,
        "distance_field_cache_bytes": 67108864
      }
    }
---
# Model files for models that are not built in (euro, half_euro, gma_48x40
# are). palletdockd itself resolves built-in names only; clients send other
# models inline (model_definition), which `palletctl localize` does from a
# model file path, e.g. inside the pod:
#   kubectl exec deploy/palletdock -- palletctl localize --server 127.0.0.1:50051 REQUEST.json
# with "model": "/etc/palletdock/models/iso_1200x1000.json" in the request.
apiVersion: v1
kind: ConfigMap
metadata:
  name: palletdock-models
  labels:
    app.kubernetes.io/name: palletdock
data:
  iso_1200x1000.json: |
    {"name": "iso_1200x1000", "symmetric_half_turn": true,
     "blocks": [
      {"x": 0.0725, "y": -0.55, "depth": 0.145, "width": 0.100},
      {"x": 0.0725, "y": 0.0, "depth": 0.145, "width": 0.145},
      {"x": 0.0725, "y": 0.55, "depth": 0.145, "width": 0.100},
      {"x": 0.5, "y": -0.55, "depth": 0.145, "width": 0.100},
      {"x": 0.5, "y": 0.0, "depth": 0.145, "width": 0.145},
      {"x": 0.5, "y": 0.55, "depth": 0.145, "width": 0.100},
      {"x": 0.9275, "y": -0.55, "depth": 0.145, "width": 0.100},
      {"x": 0.9275, "y": 0.0, "depth": 0.145, "width": 0.145},
      {"x": 0.9275, "y": 0.55, "depth": 0.145, "width": 0.100}]}
