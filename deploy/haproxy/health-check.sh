#!/bin/sh
# haproxy's external check of a palletdockd replica (deploy/haproxy/haproxy.cfg):
# haproxy runs it as `health-check.sh PROXY_ADDR PROXY_PORT SERVER_ADDR SERVER_PORT`;
# it asks the replica's grpc.health.v1 service, and exits 0 only for SERVING
# (palletdock-health-probe: 1 for NOT_SERVING, a draining replica, or no answer).
case "$3" in
  *:*) address="[$3]:$4" ;;  # IPv6
  *) address="$3:$4" ;;
esac
# palletdock-health-probe is looked up on the PATH haproxy gives (external-check path).
exec palletdock-health-probe "$address" 2
