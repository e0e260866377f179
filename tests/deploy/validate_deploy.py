#!/usr/bin/env python3
"""Static checks of deploy/: what a Docker engine, a cluster or Grafana would
reject or silently get wrong, checked against the repository itself (files
that must exist, ports and names that must agree, metric names the server
really registers). One check per invocation, so ctest reports each:

  validate_deploy.py REPO_ROOT CHECK [EXECUTABLE...]

CHECK is one of: promtool, yamllint, dockerfile, compose, k8s, grafana, and,
with the executables, config (PALLETDOCKD PALLETCTL), probe (PALLETDOCKD
HEALTH_PROBE), runtime-packages (PALLETDOCKD HEALTH_PROBE) and prometheus (PALLETDOCKD PALLETCTL: a real Prometheus scrapes
a real palletdockd on loopback while palletctl makes calls).
A missing tool is a failure that says to run deploy/install-deps.sh.
"""

import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request

try:
    import yaml
except ImportError:
    sys.exit("python3-yaml is missing: run deploy/install-deps.sh")

ROOT = ""
FAILURES = []


def path(*parts):
    return os.path.join(ROOT, *parts)


def check(condition, message):
    if not condition:
        FAILURES.append(message)
    return condition


def need_tool(name):
    tool = shutil.which(name)
    if tool is None:
        sys.exit(f"{name} is not installed: run deploy/install-deps.sh")
    return tool


def run(args, **kwargs):
    return subprocess.run(args, capture_output=True, text=True, timeout=120, **kwargs)


def load_yaml_docs(file):
    with open(file) as f:
        return [d for d in yaml.safe_load_all(f) if d is not None]


def server_metrics():
    """Registered metric names by type, read from the server's registry code."""
    with open(path("server", "prometheus_metrics.cc")) as f:
        text = f.read()
    found = re.findall(r'\b(counter|gauge|histogram)\(\s*"(palletdock_[a-z0-9_]+)"', text)
    metrics = {name: kind for kind, name in found}
    if not metrics:
        sys.exit("no metric registrations found in server/prometheus_metrics.cc")
    return metrics


def server_label_names():
    """Label keys the server attaches, from its metric-reporting calls."""
    labels = {"le", "job", "instance", "version"}
    for name in os.listdir(path("server")):
        if not name.endswith(".cc"):
            continue
        with open(path("server", name)) as f:
            text = f.read()
        for call in re.finditer(r'(?:Increment|AddToGauge|Observe)\(\s*"palletdock_[a-z_]+",(.*?)\);',
                                text, re.S):
            labels.update(re.findall(r'\{"([a-z_]+)",', call.group(1)))
    return labels


def check_expr(where, expr, metrics, labels):
    """Every palletdock_ series in a PromQL expression exists, and every label
    it groups or filters by is one the server sets."""
    for series in re.findall(r"\bpalletdock_[a-z0-9_]+", expr):
        base = series
        for suffix in ("_bucket", "_sum", "_count"):
            if series.endswith(suffix) and series[: -len(suffix)] in metrics:
                base = series[: -len(suffix)]
                check(metrics[base] == "histogram", f"{where}: {series}: {base} is not a histogram")
        check(base in metrics, f"{where}: metric {series} is not registered by the server")
        if base in metrics and metrics[base] == "histogram":
            check(base != series, f"{where}: histogram {series} used without _bucket/_sum/_count")
    used = set()
    for group in re.findall(r"\b(?:by|without)\s*\(([^)]*)\)", expr):
        used.update(l.strip() for l in group.split(",") if l.strip())
    for matcher in re.findall(r"\{([^}]*)\}", expr):
        used.update(re.findall(r"([a-zA-Z_]+)\s*(?:=~|!~|!=|=)", matcher))
    for label in used:
        check(label in labels, f"{where}: label '{label}' is not one the server sets")


def check_promtool():
    promtool = need_tool("promtool")
    for args in (["check", "config", path("deploy", "prometheus", "prometheus.yml")],
                 ["check", "rules", path("deploy", "prometheus", "alerts.yml")],
                 ["test", "rules", path("tests", "deploy", "alerts_test.yml")]):
        result = run([promtool] + args)
        check(result.returncode == 0,
              f"promtool {' '.join(args)}:\n{result.stdout}{result.stderr}")
    metrics, labels = server_metrics(), server_label_names()
    for group in load_yaml_docs(path("deploy", "prometheus", "alerts.yml"))[0]["groups"]:
        for rule in group["rules"]:
            check_expr(f"alerts.yml {rule['alert']}", rule["expr"], metrics, labels)


def check_yamllint():
    yamllint = need_tool("yamllint")
    files = []
    for base, _, names in os.walk(path("deploy")):
        files += [os.path.join(base, n) for n in names if n.endswith((".yml", ".yaml"))]
    files.append(path("tests", "deploy", "alerts_test.yml"))
    config = "{extends: default, rules: {line-length: {max: 140}, document-start: disable, truthy: {check-keys: false}}}"
    result = run([yamllint, "--strict", "-d", config] + sorted(files))
    check(result.returncode == 0, f"yamllint:\n{result.stdout}{result.stderr}")


def dockerfile_instructions(file):
    """(instruction, arguments) with continuation lines joined, comments dropped."""
    with open(file) as f:
        text = f.read()
    logical, current = [], ""
    for line in text.splitlines():
        if not current and (not line.strip() or line.lstrip().startswith("#")):
            continue
        if line.endswith("\\"):
            current += line[:-1] + " "
            continue
        logical.append(current + line)
        current = ""
    result = []
    for line in logical:
        word, _, rest = line.strip().partition(" ")
        result.append((word.upper(), rest.strip()))
    return result


def cmake_executables():
    """OUTPUT names of the executables the build defines, with their build-tree directory."""
    found = {}
    for directory in ("server", "client", "deploy"):
        file = path(directory, "CMakeLists.txt")
        if not os.path.exists(file):
            continue
        with open(file) as f:
            text = f.read()
        for target in re.findall(r"add_executable\(\s*([A-Za-z0-9_]+)", text):
            output = re.search(rf"set_target_properties\(\s*{target}\s+PROPERTIES\s+OUTPUT_NAME\s+(\S+)\)",
                               text)
            found[f"{directory}/{output.group(1) if output else target}"] = target
    return found


def check_dockerfile():
    dockerfile = path("deploy", "Dockerfile")
    instructions = dockerfile_instructions(dockerfile)
    stages, user, healthcheck = [], None, None
    executables = cmake_executables()
    with open(path("deploy", "Dockerfile.dockerignore")) as f:
        ignored = [l.strip() for l in f if l.strip() and not l.startswith("#")]
    for word, args in instructions:
        if word == "FROM":
            parts = args.split()
            check(parts[0].startswith("debian:bookworm"), f"Dockerfile: FROM {parts[0]} is not Debian 12")
            check(len(parts) == 3 and parts[1].upper() == "AS", f"Dockerfile: unnamed stage FROM {args}")
            stages.append(parts[-1])
        elif word == "COPY":
            parts = shlex.split(args)
            options = [p for p in parts if p.startswith("--")]
            sources = [p for p in parts if not p.startswith("--")][:-1]
            from_stage = [o.split("=", 1)[1] for o in options if o.startswith("--from=")]
            if from_stage:
                check(from_stage[0] in stages, f"Dockerfile: COPY --from={from_stage[0]}: no such earlier stage")
                continue
            for source in sources:
                check(os.path.exists(path(source)), f"Dockerfile: COPY source {source} does not exist")
                for pattern in ignored:
                    check(not re.fullmatch(pattern.replace("**/", "(.*/)?").replace("*", "[^/]*"),
                                           source.rstrip("/")),
                          f"Dockerfile: COPY source {source} is excluded by Dockerfile.dockerignore")
        elif word == "RUN":
            for script in re.findall(r"\b(deploy/[A-Za-z0-9_.-]+\.sh)", args):
                check(os.path.exists(path(script)), f"Dockerfile: RUN uses {script}, which does not exist")
            for built in re.findall(r"\bbuild/([a-z]+/[A-Za-z0-9_.-]+)", args):
                check(built in executables, f"Dockerfile: build/{built} is no executable the CMake files define")
            for target in re.findall(r"--target ((?:[A-Za-z0-9_]+ ?)+)", args):
                for t in target.split():
                    check(t in executables.values(), f"Dockerfile: --target {t} is not defined in CMake")
        elif word == "USER":
            user = args
        elif word == "HEALTHCHECK":
            healthcheck = args
    check(len(stages) >= 2, "Dockerfile: not multi-stage")
    check(user is not None and user.split(":")[0] not in ("0", "root"), f"Dockerfile: runs as root (USER {user})")
    check(healthcheck is not None and "palletdock-health-probe" in healthcheck,
          "Dockerfile: no HEALTHCHECK through palletdock-health-probe")
    check("deploy/palletdock-health-probe" in executables, "deploy/CMakeLists.txt does not build palletdock-health-probe")


def image_config():
    with open(path("deploy", "config", "palletdockd.json")) as f:
        return json.load(f)


def port_of(address):
    return int(address.rsplit(":", 1)[1])


def check_compose():
    compose_dir = path("deploy")
    compose = load_yaml_docs(path("deploy", "docker-compose.yml"))[0]
    services = compose.get("services", {})
    for name in ("palletdockd", "prometheus", "grafana"):
        check(name in services, f"docker-compose.yml: no service {name}")
    for name, service in services.items():
        check("image" in service or "build" in service, f"docker-compose.yml: {name}: neither image nor build")
        for volume in service.get("volumes", []):
            source = volume.split(":")[0]
            if source.startswith("."):
                check(os.path.exists(os.path.join(compose_dir, source)),
                      f"docker-compose.yml: {name}: volume source {source} does not exist")
            else:
                check(source in compose.get("volumes", {}),
                      f"docker-compose.yml: {name}: named volume {source} is not declared")
        for dependency in service.get("depends_on", []):
            check(dependency in services, f"docker-compose.yml: {name} depends on unknown {dependency}")
    build = services["palletdockd"]["build"]
    context = os.path.normpath(os.path.join(compose_dir, build["context"]))
    check(os.path.exists(os.path.join(context, build["dockerfile"])),
          f"docker-compose.yml: build dockerfile {build['dockerfile']} not found in {context}")
    config = image_config()
    grace = services["palletdockd"].get("stop_grace_period", "10s")
    check(float(grace.rstrip("s")) > config["drain_seconds"],
          f"docker-compose.yml: stop_grace_period {grace} does not cover drain_seconds {config['drain_seconds']}")
    grpc_port = port_of(config["listen"])
    check(any(str(p).endswith(f":{grpc_port}") for p in services["palletdockd"].get("ports", [])),
          f"docker-compose.yml: gRPC port {grpc_port} not published")
    prometheus = load_yaml_docs(path("deploy", "prometheus", "prometheus.yml"))[0]
    targets = [t for job in prometheus["scrape_configs"] for sc in job.get("static_configs", [])
               for t in sc["targets"]]
    check(f"palletdockd:{port_of(config['metrics'])}" in targets,
          f"prometheus.yml: does not scrape palletdockd:{port_of(config['metrics'])} (targets {targets})")
    datasources = load_yaml_docs(path("deploy", "grafana", "provisioning", "datasources", "prometheus.yml"))[0]
    urls = [d["url"] for d in datasources["datasources"]]
    check("http://prometheus:9090" in urls, f"grafana datasource does not point at the prometheus service: {urls}")


def selector_matches(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def check_k8s():
    k8s = path("deploy", "k8s")
    kustomization = load_yaml_docs(os.path.join(k8s, "kustomization.yaml"))[0]
    files = sorted(n for n in os.listdir(k8s) if n.endswith(".yaml") and n != "kustomization.yaml")
    check(sorted(kustomization["resources"]) == files,
          f"kustomization.yaml resources {kustomization['resources']} are not the directory's files {files}")
    objects = {}
    for name in files:
        for doc in load_yaml_docs(os.path.join(k8s, name)):
            for field in ("apiVersion", "kind", "metadata"):
                check(field in doc, f"{name}: a document has no {field}")
            objects[(doc.get("kind"), doc["metadata"]["name"])] = doc
    expected = {"Namespace": "v1", "Deployment": "apps/v1", "Service": "v1", "ConfigMap": "v1",
                "HorizontalPodAutoscaler": "autoscaling/v2", "PodDisruptionBudget": "policy/v1",
                "ServiceMonitor": "monitoring.coreos.com/v1", "PrometheusRule": "monitoring.coreos.com/v1"}
    for kind, api in expected.items():
        found = [o for (k, _), o in objects.items() if k == kind]
        check(found, f"k8s: no {kind}")
        for o in found:
            check(o["apiVersion"] == api, f"k8s: {kind} has apiVersion {o['apiVersion']}, not {api}")
    deployment = objects[("Deployment", "palletdock")]
    pod = deployment["spec"]["template"]
    pod_labels = pod["metadata"]["labels"]
    check(selector_matches(deployment["spec"]["selector"]["matchLabels"], pod_labels),
          "Deployment: selector does not match its pod labels")
    container = pod["spec"]["containers"][0]
    ports = {p["name"]: p["containerPort"] for p in container["ports"]}
    config_map = objects[("ConfigMap", "palletdock-config")]
    config = json.loads(config_map["data"]["config.json"])
    check(ports.get("grpc") == port_of(config["listen"]), "Deployment: grpc port is not the config's listen port")
    check(ports.get("metrics") == port_of(config["metrics"]), "Deployment: metrics port is not the config's")
    for probe in ("livenessProbe", "readinessProbe", "startupProbe"):
        check(container.get(probe, {}).get("grpc", {}).get("port") == ports.get("grpc"),
              f"Deployment: {probe} is not a native gRPC probe on the grpc port")
    resources = container.get("resources", {})
    for kind in ("requests", "limits"):
        for resource in ("cpu", "memory"):
            check(resource in resources.get(kind, {}), f"Deployment: no {kind}.{resource}")
    cpu_limit = float(str(resources["limits"]["cpu"]).rstrip("m")) / (1000 if str(resources["limits"]["cpu"]).endswith("m") else 1)
    check(0 < config.get("workers", 0) <= cpu_limit,
          f"ConfigMap: workers {config.get('workers')} must be set and within the CPU limit {cpu_limit}")
    grace = pod["spec"].get("terminationGracePeriodSeconds", 30)
    check(grace > config["drain_seconds"],
          f"Deployment: terminationGracePeriodSeconds {grace} does not exceed drain_seconds {config['drain_seconds']}")
    security = pod["spec"].get("securityContext", {})
    check(security.get("runAsNonRoot") is True and security.get("runAsUser", 0) != 0, "Deployment: may run as root")
    check(f"/etc/palletdock/config/config.json" in container["args"], "Deployment: --config is not the mounted file")
    for volume in pod["spec"]["volumes"]:
        name = volume["configMap"]["name"]
        check(("ConfigMap", name) in objects, f"Deployment: volume uses ConfigMap {name}, which is not defined")
    models = objects[("ConfigMap", "palletdock-models")]["data"]
    model_dir = path("deploy", "config", "models")
    check(sorted(models) == sorted(os.listdir(model_dir)),
          f"ConfigMap palletdock-models {sorted(models)} differs from deploy/config/models")
    for name, text in models.items():
        with open(os.path.join(model_dir, name)) as f:
            check(json.loads(text) == json.load(f), f"ConfigMap palletdock-models: {name} differs from its file")
    service = objects[("Service", "palletdock")]
    check(service["spec"].get("clusterIP") == "None", "Service: not headless (clusterIP: None)")
    check(selector_matches(service["spec"]["selector"], pod_labels), "Service: selector does not match the pods")
    for port in service["spec"]["ports"]:
        check(port["targetPort"] in ports, f"Service: targetPort {port['targetPort']} is no container port")
    hpa = objects[("HorizontalPodAutoscaler", "palletdock")]["spec"]
    check(hpa["scaleTargetRef"]["name"] == "palletdock" and hpa["scaleTargetRef"]["kind"] == "Deployment",
          "HPA: does not target the Deployment")
    check(1 <= hpa["minReplicas"] <= hpa["maxReplicas"], "HPA: minReplicas/maxReplicas out of order")
    check(all(m["resource"]["name"] != "cpu" or "cpu" in resources["requests"] for m in hpa["metrics"]),
          "HPA: CPU utilisation needs a CPU request")
    pdb = objects[("PodDisruptionBudget", "palletdock")]["spec"]
    check(selector_matches(pdb["selector"]["matchLabels"], pod_labels), "PDB: selector does not match the pods")
    check(pdb.get("minAvailable", 0) < hpa["minReplicas"] or "maxUnavailable" in pdb,
          "PDB: would block every voluntary disruption at minReplicas")
    rules = objects[("PrometheusRule", "palletdock")]["spec"]
    check(rules == load_yaml_docs(path("deploy", "prometheus", "alerts.yml"))[0],
          "PrometheusRule: its groups differ from deploy/prometheus/alerts.yml")
    monitor = objects[("ServiceMonitor", "palletdock")]["spec"]
    check(selector_matches(monitor["selector"]["matchLabels"], service["metadata"]["labels"]),
          "ServiceMonitor: selector does not match the Service")
    service_ports = {p["name"] for p in service["spec"]["ports"]}
    for endpoint in monitor["endpoints"]:
        check(endpoint["port"] in service_ports, f"ServiceMonitor: port {endpoint['port']} is not a Service port")


def check_grafana():
    datasources = load_yaml_docs(path("deploy", "grafana", "provisioning", "datasources", "prometheus.yml"))[0]
    uids = {d["uid"] for d in datasources["datasources"]}
    providers = load_yaml_docs(path("deploy", "grafana", "provisioning", "dashboards", "palletdock.yml"))[0]
    check(providers["providers"][0]["options"]["path"] == "/var/lib/grafana/dashboards",
          "dashboard provider path is not where compose mounts deploy/grafana/dashboards")
    with open(path("deploy", "grafana", "dashboards", "palletdock.json")) as f:
        dashboard = json.load(f)
    metrics, labels = server_metrics(), server_label_names()
    panels = dashboard["panels"]
    check(len({p["id"] for p in panels}) == len(panels), "dashboard: panel ids are not unique")
    used = set()
    for panel in panels:
        check(panel["datasource"]["uid"] in uids, f"panel '{panel['title']}': unknown datasource")
        check(panel.get("targets"), f"panel '{panel['title']}': no queries")
        for target in panel.get("targets", []):
            check_expr(f"panel '{panel['title']}'", target["expr"], metrics, labels)
            used.update(re.findall(r"\bpalletdock_[a-z_]+", target["expr"]))
    # What the issue asks the dashboard to show.
    for metric in ("palletdock_requests_total", "palletdock_request_duration_seconds_bucket",
                   "palletdock_localizations_total", "palletdock_localization_match_ratio_bucket",
                   "palletdock_trucks_active", "palletdock_dock_streams_active", "palletdock_work_queue_depth"):
        check(metric in used, f"dashboard: no panel shows {metric}")


class Server:
    """palletdockd on free loopback ports, stopped by SIGTERM on exit."""

    def __init__(self, palletdockd, *flags):
        self.process = subprocess.Popen(
            [palletdockd, "--listen", "127.0.0.1:0", "--metrics", "127.0.0.1:0", *flags],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # "palletdockd listening on 127.0.0.1:PORT, metrics on port PORT (/metrics)"
        self.banner = self.process.stdout.readline()
        match = re.search(r"listening on (\S+?),? .*metrics on port (\d+)", self.banner)
        self.address = match.group(1) if match else None
        self.metrics_port = int(match.group(2)) if match else None

    def __enter__(self):
        return self

    def __exit__(self, *unused):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            check(False, "palletdockd did not stop within 30 s of SIGTERM")

    def error_output(self):
        """What a server that failed to start said (it exits at once then)."""
        try:
            self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            return ""
        return self.process.stderr.read()


def check_probe(palletdockd, probe):
    """The container health probe says SERVING for a running server, and
    fails for a port nobody serves and for bad arguments."""
    with Server(palletdockd, "--drain-seconds", "0") as server:
        if not check(server.address, f"palletdockd did not start: {server.banner}{server.error_output()}"):
            return
        result = run([probe, server.address, "5"])
        check(result.returncode == 0, f"probe of a serving palletdockd exited {result.returncode}: {result.stderr}")
        address = server.address
    result = run([probe, address, "1"])
    check(result.returncode == 1, f"probe of a stopped palletdockd exited {result.returncode}, not 1")
    result = run([probe, address, "-3"])
    check(result.returncode == 2, f"probe with timeout -3 exited {result.returncode}, not 2")


def check_runtime_packages(palletdockd, probe):
    """deploy/runtime-packages.sh, which decides what the runtime image
    installs, names installed packages that include the owners of the gRPC,
    protobuf, prometheus-cpp and libmicrohttpd libraries the server loads, and refuses a file
    that is no dynamic executable."""
    script = path("deploy", "runtime-packages.sh")
    result = run(["bash", script, palletdockd, probe])
    if not check(result.returncode == 0, f"runtime-packages.sh failed: {result.stderr}"):
        return
    packages = result.stdout.split()
    installed = run(["dpkg-query", "-W", "-f", "${Package}\\n"] + packages)
    check(installed.returncode == 0, f"runtime-packages.sh named packages that are not installed: {installed.stderr}")
    ldd = run(["ldd", palletdockd]).stdout
    for library in ("libgrpc++.so", "libprotobuf.so", "libprometheus-cpp-core.so", "libmicrohttpd.so"):
        line = next((l for l in ldd.splitlines() if library in l), None)
        if not check(line is not None, f"palletdockd does not load {library}"):
            continue
        real = os.path.realpath(line.split("=>")[1].split()[0])
        owner = run(["dpkg-query", "-S", real]).stdout.split(":")[0]
        check(owner in packages, f"runtime-packages.sh misses {owner}, owner of {real}")
    result = run(["bash", script, path("deploy", "Dockerfile")])
    check(result.returncode != 0, "runtime-packages.sh accepted a file that is no executable")


def check_config(palletdockd, palletctl):
    """The shipped config files start the real server, and the model files
    are read by the real palletctl."""
    config_map = load_yaml_docs(path("deploy", "k8s", "configmap.yaml"))
    k8s_config = next(d for d in config_map if d["metadata"]["name"] == "palletdock-config")
    with tempfile.TemporaryDirectory() as tmp:
        k8s_file = os.path.join(tmp, "k8s-config.json")
        with open(k8s_file, "w") as f:
            f.write(k8s_config["data"]["config.json"])
        for config in (path("deploy", "config", "palletdockd.json"), k8s_file):
            with Server(palletdockd, "--config", config, "--drain-seconds", "0") as server:
                check(server.address, f"palletdockd --config {config} did not start: "
                                      f"{server.banner}{server.error_output()}")
        with open(path("deploy", "examples", "scene-clean.json")) as f:
            request = json.load(f)
        for name in sorted(os.listdir(path("deploy", "config", "models"))):
            request["model"] = path("deploy", "config", "models", name)
            request_file = os.path.join(tmp, "request.json")
            with open(request_file, "w") as f:
                json.dump(request, f)
            result = run([palletctl, "localize", "--local", "--json", request_file])
            check(result.returncode == 0, f"palletctl does not accept model {name}:\n{result.stdout}{result.stderr}")


def free_port():
    """A loopback port free now. Prometheus cannot report the port it got for
    :0, so one is picked here; the race with other processes is negligible."""
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def prometheus_query(port, query):
    url = f"http://127.0.0.1:{port}/api/v1/query?" + urllib.parse.urlencode({"query": query})
    with urllib.request.urlopen(url, timeout=5) as response:
        body = json.load(response)
    return [float(r["value"][1]) for r in body["data"]["result"]]


def wait_for(description, condition, seconds):
    """Polls `condition` until it returns true; a failure if it never does."""
    deadline = time.monotonic() + seconds
    last = None
    while time.monotonic() < deadline:
        try:
            last = condition()
            if last:
                return True
        except (OSError, ValueError, KeyError) as error:
            last = error
        time.sleep(0.5)
    check(False, f"{description}: not within {seconds} s (last: {last})")
    return False


def check_prometheus(palletdockd, palletctl):
    """A real Prometheus, with the real alert rules, scrapes palletdockd while
    palletctl makes a known number of Localize calls: the counters it stores
    must reach exactly those numbers."""
    prometheus = need_tool("prometheus")
    calls = 3
    with tempfile.TemporaryDirectory() as tmp, Server(palletdockd, "--drain-seconds", "0") as server:
        if not check(server.address, f"palletdockd did not start: {server.banner}{server.error_output()}"):
            return
        port = free_port()
        config = os.path.join(tmp, "prometheus.yml")
        with open(config, "w") as f:
            yaml.safe_dump({
                "global": {"scrape_interval": "1s", "evaluation_interval": "1s"},
                "rule_files": [path("deploy", "prometheus", "alerts.yml")],
                "scrape_configs": [{"job_name": "palletdock",
                                    "static_configs": [{"targets": [f"127.0.0.1:{server.metrics_port}"]}]}],
            }, f)
        log = open(os.path.join(tmp, "prometheus.log"), "w")
        process = subprocess.Popen([prometheus, f"--config.file={config}", f"--storage.tsdb.path={tmp}/data",
                                    f"--web.listen-address=127.0.0.1:{port}"],
                                   stdout=log, stderr=subprocess.STDOUT)
        try:
            if not wait_for("Prometheus scrapes palletdockd",
                            lambda: prometheus_query(port, 'up{job="palletdock"}') == [1.0], 60):
                return
            check(prometheus_query(port, 'sum(palletdock_requests_total{rpc="Localize"})') in ([], [0.0]),
                  "palletdock_requests_total counted Localize calls before any was made")
            for _ in range(calls):
                result = run([palletctl, "localize", "--server", server.address, "--json",
                              path("deploy", "examples", "scene-clean.json")])
                check(result.returncode == 0, f"palletctl localize --server failed: {result.stdout}{result.stderr}")
            wait_for(f"Prometheus sees {calls} OK Localize calls",
                     lambda: prometheus_query(port, 'sum(palletdock_requests_total{rpc="Localize",code="OK"})')
                     == [float(calls)], 60)
            wait_for(f"Prometheus sees {calls} localizations",
                     lambda: prometheus_query(port, "sum(palletdock_localizations_total)") == [float(calls)], 30)
            wait_for(f"Prometheus sees {calls} Localize latencies",
                     lambda: prometheus_query(
                         port, 'sum(palletdock_request_duration_seconds_count{rpc="Localize"})') == [float(calls)], 30)

            expected = sum(len(g["rules"]) for g in
                           load_yaml_docs(path("deploy", "prometheus", "alerts.yml"))[0]["groups"])

            def rules_healthy():
                url = f"http://127.0.0.1:{port}/api/v1/rules"
                with urllib.request.urlopen(url, timeout=5) as response:
                    groups = json.load(response)["data"]["groups"]
                rules = [r for g in groups for r in g["rules"]]
                return len(rules) == expected and all(r["health"] == "ok" for r in rules)
            wait_for(f"Prometheus evaluates all {expected} alert rules without error", rules_healthy, 30)
        finally:
            process.terminate()
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
            log.close()
            if FAILURES:
                with open(os.path.join(tmp, "prometheus.log")) as f:
                    print(f.read()[-3000:], file=sys.stderr)


def main():
    global ROOT
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ROOT, name = sys.argv[1], sys.argv[2]
    checks = {"promtool": check_promtool, "yamllint": check_yamllint, "dockerfile": check_dockerfile,
              "compose": check_compose, "k8s": check_k8s, "grafana": check_grafana}
    live = {"config": check_config, "probe": check_probe, "prometheus": check_prometheus,
            "runtime-packages": check_runtime_packages}
    if name in live:
        if len(sys.argv) != 5:
            sys.exit(f"{name} needs two executables (see --help)")
        live[name](sys.argv[3], sys.argv[4])
    elif name in checks:
        checks[name]()
    else:
        sys.exit(f"unknown check {name}")
    for failure in FAILURES:
        print("FAIL:", failure, file=sys.stderr)
    print(f"{name}: {'FAILED' if FAILURES else 'ok'}")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
