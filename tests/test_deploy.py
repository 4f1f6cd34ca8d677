"""The deployment files agree with each other and with the app.

deploy/kubernetes.yaml, the Dockerfile and .dockerignore are read
as text (no Docker engine needed); the probes' paths are checked against the routes of
``app.main.app``; the HEALTHCHECK command and the launcher are run for real. The image
itself is exercised by scripts/docker-smoke.sh (``SSP_DOCKER_SMOKE=1`` runs it here).
"""

from __future__ import annotations

import fnmatch
import importlib.util
import json
import os
import re
import shlex
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from http.server import BaseHTTPRequestHandler, HTTPServer
from pathlib import Path
from typing import Any

import pytest
import yaml

from bench.proc import free_port

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = ROOT / "deploy" / "kubernetes.yaml"
DOCKERFILE = ROOT / "Dockerfile"
DOCKERIGNORE = ROOT / ".dockerignore"
SMOKE = ROOT / "scripts" / "docker-smoke.sh"


# ------------------------------------------------------------------ reading the files


def parse_dockerfile(text: str) -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) pairs; comments dropped, continuation lines joined."""
    out: list[tuple[str, str]] = []
    pending = ""
    for raw in text.splitlines():
        line = raw.strip()
        if not pending and (not line or line.startswith("#")):
            continue
        if pending and line.startswith("#"):  # comment lines inside a continuation
            continue
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        line = pending + line
        pending = ""
        word, _, rest = line.partition(" ")
        out.append((word.upper(), rest.strip()))
    assert not pending, "the Dockerfile ends inside a continued line"
    return out


def stages(instructions: list[tuple[str, str]]) -> list[list[tuple[str, str]]]:
    """The instructions of each FROM stage, its FROM first."""
    result: list[list[tuple[str, str]]] = []
    for ins in instructions:
        if ins[0] == "FROM":
            result.append([ins])
        elif result:
            result[-1].append(ins)
    return result


def strip_flags(args: str) -> str:
    """The arguments without their leading --flag=value options (--interval=, --from=)."""
    while args.startswith("--"):
        _, _, args = args.partition(" ")
        args = args.lstrip()
    return args


def flags(args: str) -> dict[str, str]:
    found = {}
    for word in args.split():
        if not word.startswith("--"):
            break
        key, _, value = word[2:].partition("=")
        found[key] = value
    return found


@pytest.fixture(scope="module")
def dockerfile() -> list[tuple[str, str]]:
    return parse_dockerfile(DOCKERFILE.read_text())


@pytest.fixture(scope="module")
def final_stage(dockerfile: list[tuple[str, str]]) -> list[tuple[str, str]]:
    return stages(dockerfile)[-1]


@pytest.fixture(scope="module")
def manifests() -> dict[str, dict[str, Any]]:
    docs = [d for d in yaml.safe_load_all(MANIFEST.read_text()) if d]
    kinds = [d["kind"] for d in docs]
    assert len(kinds) == len(set(kinds)), f"one object of each kind expected, got {kinds}"
    return {d["kind"]: d for d in docs}


@pytest.fixture(scope="module")
def container(manifests: dict[str, dict[str, Any]]) -> dict[str, Any]:
    containers = manifests["Deployment"]["spec"]["template"]["spec"]["containers"]
    assert len(containers) == 1
    return containers[0]


def exposed_ports(final_stage: list[tuple[str, str]]) -> set[int]:
    ports = set()
    for word, args in final_stage:
        if word == "EXPOSE":
            ports |= {int(p.split("/")[0]) for p in args.split()}
    return ports


def image_user(final_stage: list[tuple[str, str]]) -> str:
    users = [args for word, args in final_stage if word == "USER"]
    assert users, "the final stage sets no USER, so the image runs as root"
    return users[-1]


def resolve_port(port: int | str, container: dict[str, Any]) -> int:
    if isinstance(port, int):
        return port
    named = {p.get("name"): p["containerPort"] for p in container["ports"]}
    assert port in named, f"port name {port!r} is not a port of the container"
    return named[port]


def real_app() -> Any:
    """``app.main.app``; skipped only while app.main does not exist yet."""
    if importlib.util.find_spec("app.main") is None:
        pytest.skip("app.main is not written yet")
    from app.main import app

    return app


def route_match(app: Any, path: str, method: str) -> str:
    """How ``app.routes`` take an HTTP request: "full", "partial" (path, not method), "none".

    Asks each route (``BaseRoute.matches``), so routes of included routers count too.
    """
    from starlette.routing import Match

    scope = {
        "type": "http",
        "path": path,
        "method": method,
        "root_path": "",
        "path_params": {},
        "headers": [],
        "query_string": b"",
    }
    best = "none"
    for route in app.routes:
        match, _ = route.matches(scope)
        if match == Match.FULL:
            return "full"
        if match == Match.PARTIAL:
            best = "partial"
    return best


# ------------------------------------------------------------------ Dockerfile


def test_dockerfile_has_a_base_image_argument_and_two_stages(dockerfile):
    args_before_from = []
    for word, args in dockerfile:
        if word == "FROM":
            break
        if word == "ARG":
            args_before_from.append(args)
    base = [a for a in args_before_from if a.split("=")[0] == "BASE_IMAGE"]
    assert base, "no ARG BASE_IMAGE before the first FROM"
    default = base[0].partition("=")[2]
    assert re.fullmatch(r"python:3\.1[1-9](\.\d+)?-slim(-\w+)?", default), default

    froms = [args for word, args in dockerfile if word == "FROM"]
    assert len(froms) >= 2, "expected a builder stage and a runtime stage"
    for args in froms:
        assert strip_flags(args).split()[0] in ("${BASE_IMAGE}", "$BASE_IMAGE"), args


def test_runtime_stage_copies_the_venv_from_the_builder(dockerfile, final_stage):
    builder = strip_flags(stages(dockerfile)[0][0][1]).split()
    assert builder[-2].upper() == "AS"
    copies = [flags(a).get("from") for w, a in final_stage if w == "COPY"]
    assert builder[-1] in copies, "the runtime stage copies nothing from the builder"
    runs = " ".join(a for w, a in stages(dockerfile)[0] if w == "RUN")
    assert "pip install --no-deps --no-build-isolation ." in runs


def test_builder_installs_the_hashed_runtime_lock_before_the_project(dockerfile):
    """The image gets exactly the versions that requirements/runtime.lock pins, each file
    checked against its hash, and then the project with no dependency of its own."""
    builder = stages(dockerfile)[0]
    copies = [strip_flags(a).split()[:-1] for w, a in builder if w == "COPY"]
    runs = [a for w, a in builder if w == "RUN"]
    lock = "requirements/runtime.lock"
    lock_run = next(i for i, a in enumerate(runs) if f"pip install --require-hashes -r {lock}" in a)
    project_run = next(i for i, a in enumerate(runs) if "--no-deps --no-build-isolation ." in a)
    assert lock_run < project_run
    assert copies[0] == [lock], "the lock alone first, so its layer outlives source changes"
    assert not any(re.search(r"pip install(?! --)", a) for a in runs), "an unpinned install"


def test_image_runs_as_a_fixed_non_root_uid(final_stage, manifests):
    user = image_user(final_stage)
    uid, _, gid = user.partition(":")
    assert uid.isdigit(), f"USER {user}: a numeric uid lets Kubernetes check runAsNonRoot"
    assert int(uid) != 0
    pod = manifests["Deployment"]["spec"]["template"]["spec"]["securityContext"]
    assert pod["runAsNonRoot"] is True
    assert pod["runAsUser"] == int(uid)
    if gid:
        assert pod["runAsGroup"] == int(gid)


def test_cmd_is_exec_form_and_runs_the_service(final_stage):
    cmds = [args for word, args in final_stage if word == "CMD"]
    assert cmds, "no CMD"
    argv = json.loads(cmds[-1])  # exec form is a JSON array; shell form would not parse
    assert isinstance(argv, list) and all(isinstance(a, str) for a in argv)
    assert argv[0] in ("python", "python3", "/opt/venv/bin/python")
    assert argv[1:] == ["-m", "app"], argv


def test_expose_and_environment(final_stage):
    assert exposed_ports(final_stage) == {8000}
    env = " ".join(args for word, args in final_stage if word == "ENV")
    assert re.search(r"\bPYTHONDONTWRITEBYTECODE=1\b", env)
    assert re.search(r"\bPYTHONUNBUFFERED=1\b", env)
    assert re.search(r"\bSSP_WORKERS=1\b", env)
    assert re.search(r"\bPATH=/opt/venv/bin:", env)


def healthcheck_argv(final_stage) -> list[str]:
    checks = [args for word, args in final_stage if word == "HEALTHCHECK"]
    assert checks, "no HEALTHCHECK"
    rest = strip_flags(checks[-1])
    assert rest.startswith("CMD "), rest
    body = rest[4:].strip()
    return json.loads(body) if body.startswith("[") else ["/bin/sh", "-c", body]


def test_healthcheck_uses_no_curl_and_probes_livez(final_stage):
    argv = healthcheck_argv(final_stage)
    assert "curl" not in " ".join(argv) and "wget" not in " ".join(argv)
    assert "/livez" in " ".join(argv)


class _Health(BaseHTTPRequestHandler):
    status = 200

    def do_GET(self):
        code = self.status if self.path == "/livez" else 404
        self.send_response(code)
        self.end_headers()
        self.wfile.write(b"{}")

    def log_message(self, *args):
        pass


@pytest.mark.parametrize(("status", "healthy"), [(200, True), (503, False)])
def test_healthcheck_command_passes_and_fails(final_stage, status, healthy):
    argv = healthcheck_argv(final_stage)
    assert argv[0] in ("python", "python3")
    handler = type("Handler", (_Health,), {"status": status})
    server = HTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        env = {**os.environ, "SSP_PORT": str(server.server_address[1])}
        done = subprocess.run([sys.executable, *argv[1:]], env=env, capture_output=True, timeout=30)
        assert (done.returncode == 0) is healthy, done.stderr.decode()
    finally:
        server.shutdown()
        server.server_close()


def test_healthcheck_command_fails_with_no_server(final_stage):
    argv = healthcheck_argv(final_stage)
    env = {**os.environ, "SSP_PORT": str(free_port())}
    done = subprocess.run([sys.executable, *argv[1:]], env=env, capture_output=True, timeout=30)
    assert done.returncode != 0


def test_dockerignore_keeps_out_local_state_and_keeps_in_what_is_copied(dockerfile):
    patterns = [
        p.strip().rstrip("/")
        for p in DOCKERIGNORE.read_text().splitlines()
        if p.strip() and not p.startswith("#")
    ]
    assert not any(p.startswith("!") for p in patterns), "re-inclusions are not handled here"

    def ignored(path: str) -> bool:
        parts = path.split("/")
        prefixes = ["/".join(parts[: i + 1]) for i in range(len(parts))]
        for p in patterns:
            pat = p.replace("**/", "")
            if any(fnmatch.fnmatchcase(x, p) for x in prefixes):
                return True
            if p.startswith("**/") and any(fnmatch.fnmatchcase(part, pat) for part in parts):
                return True
        return False

    for path in (".venv", ".git", ".smoke", "tests", "ssp_core/__pycache__", ".pytest_cache"):
        assert ignored(path), f"{path} goes into the build context"
    sources = [
        strip_flags(a).split()[:-1]
        for s in stages(dockerfile)
        for w, a in s
        if w == "COPY" and "from" not in flags(a)
    ]
    for src in (x for group in sources for x in group):
        assert not ignored(src), f".dockerignore drops {src}, which the Dockerfile copies"
        assert (ROOT / src).exists(), f"the Dockerfile copies {src}, which does not exist"


# ------------------------------------------------------------------ Kubernetes manifest


def test_manifest_has_the_three_objects(manifests):
    assert set(manifests) == {"Deployment", "Service", "HorizontalPodAutoscaler"}
    assert manifests["Deployment"]["apiVersion"] == "apps/v1"
    assert manifests["HorizontalPodAutoscaler"]["apiVersion"] == "autoscaling/v2"


def test_container_port_is_the_exposed_port(container, final_stage):
    assert [p["containerPort"] for p in container["ports"]] == sorted(exposed_ports(final_stage))


def test_probes_hit_livez_and_readyz_on_the_container_port(container):
    live = container["livenessProbe"]["httpGet"]
    ready = container["readinessProbe"]["httpGet"]
    assert live["path"] == "/livez"
    assert ready["path"] == "/readyz"
    for probe in (live, ready):
        assert resolve_port(probe["port"], container) == 8000


def test_probe_paths_are_get_routes_of_the_app(container):
    app = real_app()
    for probe in ("livenessProbe", "readinessProbe"):
        path = container[probe]["httpGet"]["path"]
        assert route_match(app, path, "GET") == "full", f"{probe}: no GET {path} in app.main.app"
    # the check can tell: a path that is not there, and a method that is not allowed
    assert route_match(app, path + "-not-a-route", "GET") == "none"
    assert route_match(app, "/v1/analyses", "POST") == "full"
    assert route_match(app, "/v1/analyses", "GET") == "partial"


def test_container_is_locked_down_with_requests_and_limits(container):
    env = {e["name"]: e.get("value") for e in container.get("env", [])}
    assert env.get("SSP_WORKERS", "").isdigit() and int(env["SSP_WORKERS"]) >= 1
    sc = container["securityContext"]
    assert sc["allowPrivilegeEscalation"] is False
    assert sc["readOnlyRootFilesystem"] is True
    # a read-only root needs a writable /tmp (tempfile, multiprocessing's forkserver)
    assert "/tmp" in {m["mountPath"] for m in container.get("volumeMounts", [])}

    def quantity(q: str | int) -> float:
        units = {"m": 1e-3, "Ki": 2**10, "Mi": 2**20, "Gi": 2**30, "k": 1e3, "M": 1e6, "G": 1e9}
        m = re.fullmatch(r"([0-9.]+)([A-Za-z]*)", str(q))
        assert m, q
        return float(m[1]) * units.get(m[2], 1) if m[2] else float(m[1])

    res = container["resources"]
    for key in ("cpu", "memory"):
        assert quantity(res["requests"][key]) <= quantity(res["limits"][key]), key


def test_service_routes_port_80_to_the_pods(manifests, container):
    svc = manifests["Service"]["spec"]
    pod_labels = manifests["Deployment"]["spec"]["template"]["metadata"]["labels"]
    assert svc["selector"].items() <= pod_labels.items()
    (port,) = svc["ports"]
    assert port["port"] == 80
    assert resolve_port(port["targetPort"], container) == 8000


def test_deployment_selector_matches_its_pods(manifests):
    spec = manifests["Deployment"]["spec"]
    assert spec["selector"]["matchLabels"].items() <= spec["template"]["metadata"]["labels"].items()


def test_hpa_scales_the_deployment_on_cpu(manifests):
    hpa = manifests["HorizontalPodAutoscaler"]["spec"]
    target = hpa["scaleTargetRef"]
    assert target["kind"] == "Deployment"
    assert target["apiVersion"] == "apps/v1"
    assert target["name"] == manifests["Deployment"]["metadata"]["name"]
    assert 1 <= hpa["minReplicas"] <= hpa["maxReplicas"]
    cpu = [m for m in hpa["metrics"] if m["type"] == "Resource" and m["resource"]["name"] == "cpu"]
    assert cpu and cpu[0]["resource"]["target"]["type"] == "Utilization"
    assert 0 < cpu[0]["resource"]["target"]["averageUtilization"] <= 100
    # the HPA owns the replica count; a fixed one would be reset on every apply
    assert "replicas" not in manifests["Deployment"]["spec"]


# ------------------------------------------------------------------ launcher


def test_launcher_reads_its_environment(monkeypatch):
    from app.__main__ import APP, uvicorn_options
    from app.settings import Settings

    assert APP == "app.main:app"
    defaults = uvicorn_options(Settings())
    assert (defaults["port"], defaults["workers"], defaults["timeout_keep_alive"]) == (8000, 1, 5)
    for name, value in {"HOST": "0.0.0.0", "PORT": "9001", "WORKERS": "3",
                        "LOG_LEVEL": "debug", "KEEP_ALIVE_S": "75"}.items():  # fmt: skip
        monkeypatch.setenv(f"SSP_{name}", value)
    got = uvicorn_options(Settings())
    assert (got["host"], got["port"], got["workers"], got["log_level"]) == (
        "0.0.0.0",
        9001,
        3,
        "debug",
    )
    assert got["timeout_keep_alive"] == 75


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("SSP_WORKERS", "0"),
        ("SSP_WORKERS", "two"),
        ("SSP_PORT", "70000"),
        ("SSP_LOG_LEVEL", "loud"),
    ],
)
def test_launcher_rejects_bad_settings_with_exit_2(name, value):
    env = {**os.environ, name: value}
    done = subprocess.run(
        [sys.executable, "-m", "app"], env=env, cwd=ROOT, capture_output=True, timeout=60
    )
    assert done.returncode == 2
    assert name.encode() in done.stderr


def test_launcher_serves_the_app_and_stops_on_sigterm():
    real_app()  # skips while the app is not there
    port = free_port()
    env = {
        **os.environ,
        "SSP_HOST": "127.0.0.1",
        "SSP_PORT": str(port),
        "SSP_WORKERS": "1",
        "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "app"],
        env=env,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    try:
        deadline = time.monotonic() + 120
        status = None
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/livez", timeout=5) as r:
                    status = r.status
                    break
            except OSError:
                time.sleep(0.2)
        assert status == 200, "the launcher never served /livez"
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=60)
        # uvicorn shuts down gracefully, then re-raises the signal it caught
        assert proc.returncode in (0, -signal.SIGTERM), out.decode()[-2000:]
        assert b"Application shutdown complete" in out, out.decode()[-2000:]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


# ------------------------------------------------------------------ the image smoke test


def test_smoke_script_is_valid_bash():
    done = subprocess.run(["bash", "-n", str(SMOKE)], capture_output=True)
    assert done.returncode == 0, done.stderr.decode()


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("SSP_DOCKER_SMOKE") != "1", reason="set SSP_DOCKER_SMOKE=1")
@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="needs root")
def test_image_smoke():
    """Build the Dockerfile with buildah and run the image under chroot (minutes)."""
    done = subprocess.run(["bash", str(SMOKE)], capture_output=True, timeout=1800)
    tail = done.stderr.decode()[-4000:]
    assert done.returncode == 0, tail
    assert "[smoke] PASS" in tail, shlex.quote(tail)


def test_manifest_sets_only_real_settings(manifests):
    """Every SSP_* variable the Deployment sets is a setting the service reads."""
    from app.settings import Settings

    known = {f"SSP_{name.upper()}" for name in Settings.model_fields}
    containers = manifests["Deployment"]["spec"]["template"]["spec"]["containers"]
    names = {
        e["name"] for c in containers for e in c.get("env", []) if e["name"].startswith("SSP_")
    }
    assert names, "the manifest sets no SSP_* variable"
    assert names <= known, names - known


def test_readme_documents_every_setting():
    from app.settings import Settings

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    missing = [
        f"SSP_{n.upper()}" for n in Settings.model_fields if f"SSP_{n.upper()}" not in readme
    ]
    assert not missing, missing
