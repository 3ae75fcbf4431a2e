#!/usr/bin/env python3
"""Checks deploy/: every Kubernetes manifest parses and has the objects docs/cluster.md
describes, and every flag that a manifest, a systemd unit or a Slurm script passes to evo-master,
evo-worker or evo-ctl exists in that binary's --help. No cluster is needed.

usage: check_deploy.py SOURCE_DIR BIN_DIR
"""
import pathlib
import re
import shlex
import subprocess
import sys

import yaml

src = pathlib.Path(sys.argv[1])
bindir = pathlib.Path(sys.argv[2])
problems = []
helps = {}


def help_flags(binary):
    if binary not in helps:
        out = subprocess.run([str(bindir / binary), "--help"], capture_output=True, text=True,
                             timeout=30)
        if out.returncode != 0:
            problems.append(f"{binary} --help exited {out.returncode}")
        helps[binary] = set(re.findall(r"(--[a-z][a-z0-9-]*)", out.stdout))
    return helps[binary]


def check_command(where, argv):
    """argv: the binary (path or name) and its arguments."""
    if not argv:
        return
    binary = pathlib.PurePath(argv[0]).name
    if binary not in ("evo-master", "evo-worker", "evo-ctl"):
        return
    known = help_flags(binary)
    for arg in argv[1:]:
        if not arg.startswith("--"):
            continue
        flag = arg.split("=", 1)[0]
        if flag not in known:
            problems.append(f"{where}: {binary} has no option {flag}")


# Kubernetes.
kinds = {}
for path in sorted((src / "deploy/k8s").glob("*.yaml")):
    try:
        docs = [d for d in yaml.safe_load_all(path.read_text()) if d is not None]
    except yaml.YAMLError as e:
        problems.append(f"{path}: does not parse: {e}")
        continue
    for doc in docs:
        for field in ("apiVersion", "kind", "metadata"):
            if field not in doc:
                problems.append(f"{path}: a document without {field}")
        kind, name = doc.get("kind"), doc.get("metadata", {}).get("name")
        kinds[(kind, name)] = doc
        spec = doc.get("spec", {}).get("template", {}).get("spec", {})
        for c in spec.get("containers", []):
            check_command(f"{path.name} {kind}/{name} container {c.get('name')}",
                          list(c.get("command", [])) + list(c.get("args", [])))
            ports = {p.get("name") for p in c.get("ports", [])}
            for probe in ("readinessProbe", "livenessProbe"):
                port = c.get(probe, {}).get("httpGet", {}).get("port")
                if port is not None and isinstance(port, str) and port not in ports:
                    problems.append(f"{path.name} {kind}/{name}: {probe} on unknown port {port}")
        for v in spec.get("volumes", []):
            secret = v.get("secret", {}).get("secretName")
            if secret and ("Secret", secret) not in kinds and secret != "evo-keys":
                problems.append(f"{path.name}: volume from unknown Secret {secret}")

for want in [("StatefulSet", "evo-master"), ("Service", "evo-master"), ("Deployment", "evo-worker"),
             ("Secret", "evo-keys")]:
    if want not in kinds:
        problems.append(f"deploy/k8s: no {want[0]} {want[1]}")
master = kinds.get(("StatefulSet", "evo-master"), {})
if master:
    if master["spec"].get("replicas") != 1:
        problems.append("the master StatefulSet must have exactly one replica (one SQLite writer)")
    if not master["spec"].get("volumeClaimTemplates"):
        problems.append("the master StatefulSet has no PersistentVolumeClaim for its database")
secret = kinds.get(("Secret", "evo-keys"), {})
for key in ("server.key", "server.key_secret", "worker.key", "worker.key_secret", "operator.key"):
    if secret and key not in secret.get("stringData", {}):
        problems.append(f"Secret evo-keys does not name {key}")
if not (src / "deploy/k8s/Containerfile").is_file():
    problems.append("deploy/k8s/Containerfile is missing")

# systemd units: ExecStart lines (specifiers like %i stay as they are).
for path in sorted((src / "deploy/systemd").glob("*.service")):
    for line in path.read_text().splitlines():
        if line.startswith("ExecStart="):
            check_command(path.name, shlex.split(line.split("=", 1)[1]))

# Slurm scripts: every line that runs one of our binaries.
for path in sorted((src / "deploy/slurm").glob("*.sbatch")):
    for n, line in enumerate(path.read_text().splitlines(), 1):
        line = line.split("#", 1)[0]
        for binary in ("evo-master", "evo-worker", "evo-ctl"):
            m = re.search(rf"\b{binary}\b(.*)", line)
            if m:
                check_command(f"{path.name}:{n}", [binary] + re.findall(r"--[a-z][a-z0-9-]*", m.group(1)))

if problems:
    print("\n".join(problems))
    sys.exit(1)
print(f"deploy/: {len(kinds)} Kubernetes objects parse; every flag passed exists "
      f"({', '.join(sorted(helps))})")
