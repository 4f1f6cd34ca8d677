#!/usr/bin/env bash
# Smoke test of the container image without a Docker engine.
#
#   sudo bash scripts/docker-smoke.sh [--fresh] [--keep]
#
# 1. base:  a Debian bookworm rootfs (debootstrap, minbase + python3, python3-venv,
#           python3-pip, ca-certificates) imported with buildah as
#           localhost/ssp-base-python:bookworm, a stand-in for python:3.x-slim;
#           cached between runs in the cache directory.
# 2. build: the project's own Dockerfile, unchanged, with
#           buildah bud --isolation chroot --build-arg BASE_IMAGE=<that base>;
#           this machine's pip settings and CA bundle go in as build secrets only.
# 3. run:   the image's own CMD, ENV, WORKDIR and USER, under chroot of the
#           mounted image root (private mount and pid namespaces, /proc and /dev
#           mounted, root read-only with a tmpfs /tmp), on a free loopback port;
#           then GET /livez, GET /readyz, POST /v1/analyses (L5/S1 compression
#           within 1 % of 339 N), POST /v1/reports?format=pdf (the embedded font is
#           in the image), the uid of every process, and the image's
#           HEALTHCHECK command run the same way (and failing with no server).
# 4. cleanup (trap): server stopped, image unmounted, working container and smoke
#           image removed; the cached base stays.
#
# Needs root. Installs buildah and debootstrap with apt-get when missing.
# Environment:
#   SSP_SMOKE_CACHE    cache directory (default: <repo>/.smoke); --fresh empties it first
#   SSP_SMOKE_CONTEXT  build context (default: the repository)
#   SSP_SMOKE_WORKERS  SSP_WORKERS for the run (default 2, to exercise the multi-process path)
#   SSP_SMOKE_READONLY 1 (default): image root read-only with a tmpfs on /tmp, as
#                      deploy/kubernetes.yaml runs it; 0: writable, as a plain `docker run`
#   SSP_SMOKE_ENV      more NAME=VALUE settings for the run, space-separated
#                      (e.g. SSP_BATCH_PROCESSES=2)
#   SSP_SMOKE_MIRROR   Debian mirror for debootstrap (default: the one apt uses here)
#   SSP_SMOKE_PIP_CONF pip.conf to hand to the build as is (default: made from this
#                      machine's pip configuration files and PIP_* variables)
#   SSP_SMOKE_TIMEOUT  seconds to wait for the server to answer (default 120)
#   SSP_SMOKE_VERBOSE  1: stream the build log instead of printing its tail on failure
set -Eeuo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
CONTEXT=$(cd "${SSP_SMOKE_CONTEXT:-$REPO}" && pwd)
CACHE=${SSP_SMOKE_CACHE:-$REPO/.smoke}
WORKERS=${SSP_SMOKE_WORKERS:-2}
READONLY=${SSP_SMOKE_READONLY:-1}
TIMEOUT=${SSP_SMOKE_TIMEOUT:-120}
VERBOSE=${SSP_SMOKE_VERBOSE:-0}

SUITE=bookworm
VARIANT=minbase
BASE_PACKAGES=python3,python3-venv,python3-pip,ca-certificates
BASE_IMAGE=localhost/ssp-base-python:$SUITE
IMAGE=localhost/ssp:smoke
CTR_NAME=ssp-smoke-run
# Bump when the recipe of the base image changes: a cached base with another key is rebuilt.
BASE_KEY="v1:$SUITE:$VARIANT:$BASE_PACKAGES"

ANALYSIS_BODY='{"subject":{"sex":"male","percentile":50},"posture":{"trunk":{"flexion_deg":90,"lateral_bend_deg":0,"axial_rotation_deg":0},"right":{"upper_arm":{"vertical_deg":-90,"horizontal_deg":90},"forearm":{"vertical_deg":-90,"horizontal_deg":90},"upper_leg_deg":90,"lower_leg_deg":90},"left":{"upper_arm":{"vertical_deg":-90,"horizontal_deg":90},"forearm":{"vertical_deg":-90,"horizontal_deg":90},"upper_leg_deg":90,"lower_leg_deg":90}}}'
EXPECTED_L5S1_N=339
TOLERANCE=0.01

FRESH=0
KEEP=0
for arg in "$@"; do
    case $arg in
        --fresh) FRESH=1 ;;
        --keep) KEEP=1 ;;  # keep the smoke image (for poking at it); the run container still goes
        -h|--help) sed -n '2,/^set -E/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
        *) echo "unknown argument: $arg (try --help)" >&2; exit 2 ;;
    esac
done

log() { printf '[smoke] %s\n' "$*" >&2; }
die() { log "FAIL: $*"; exit 1; }

# ------------------------------------------------------------------ phases and timing
T0=$(date +%s.%N)
PHASE=""
PHASE_T0=""
PHASE_TIMES=()
elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
phase() {
    phase_end
    PHASE=$1
    PHASE_T0=$(date +%s.%N)
    log "=== $PHASE"
}
phase_end() {
    if [[ -n $PHASE ]]; then
        local t
        t=$(elapsed "$PHASE_T0")
        PHASE_TIMES+=("$(printf '%-8s %7ss' "$PHASE" "$t")")
        log "--- $PHASE done in ${t}s"
        PHASE=""
    fi
}

# ------------------------------------------------------------------ state for cleanup
SERVER_PID=""
MOUNTED=0
WORK=""
RESULT=1

B() { TMPDIR="$CACHE/tmp" buildah --root "$CACHE/storage" --runroot "$RUNROOT" --storage-driver vfs "$@"; }

# Processes whose root directory is the mounted image root: the ones this script started.
image_pids() {
    [[ -n ${MNT:-} ]] || return 0
    local p
    for p in /proc/[0-9]*; do
        [[ $(readlink "$p/root" 2>/dev/null) == "$MNT" ]] && echo "${p#/proc/}"
    done
    return 0
}

stop_server() {
    [[ -n $SERVER_PID ]] || return 0
    if kill -0 "$SERVER_PID" 2>/dev/null; then
        # The namespace's init is the server itself (unshare's only child): a SIGTERM to
        # it is uvicorn's graceful shutdown; when it exits the kernel ends the namespace.
        local child
        child=$(pgrep -P "$SERVER_PID" || true)
        [[ -n $child ]] && kill -TERM "$child" 2>/dev/null || true
        for _ in $(seq 50); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.2; done
        if kill -0 "$SERVER_PID" 2>/dev/null; then
            log "server did not stop on SIGTERM; killing it"
            [[ -n $child ]] && kill -KILL "$child" 2>/dev/null || true
            kill -KILL "$SERVER_PID" 2>/dev/null || true
        fi
    fi
    wait "$SERVER_PID" 2>/dev/null || true
    SERVER_PID=""
    local p
    for p in $(image_pids); do
        log "killing leftover process $p"
        kill -KILL "$p" 2>/dev/null || true
    done
    rm -f "$CACHE/server.pid"
}

cleanup() {
    local rc=$?
    trap - EXIT INT TERM
    set +e
    phase cleanup
    stop_server
    if command -v buildah >/dev/null && [[ -d $CACHE/storage ]]; then
        if ((MOUNTED)); then B umount "$CTR_NAME" >/dev/null 2>&1; fi
        B rm "$CTR_NAME" >/dev/null 2>&1
        if ((KEEP)); then
            log "keeping $IMAGE (--keep)"
        else
            B rmi -f "$IMAGE" >/dev/null 2>&1
        fi
        B rmi --prune >/dev/null 2>&1  # dangling leftovers of this build; the tagged base stays
    fi
    [[ -n $WORK ]] && rm -rf "$WORK"
    phase_end
    log "phase times:"
    local line
    for line in "${PHASE_TIMES[@]}"; do log "  $line"; done
    log "  total    $(printf '%7s' "$(elapsed "$T0")")s"
    if ((RESULT == 0 && rc == 0)); then
        log "PASS"
    else
        ((rc != 0)) || rc=1
        log "FAILED (exit $rc)"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'log "error at line $LINENO: $BASH_COMMAND"' ERR

# ------------------------------------------------------------------ tools
phase tools
[[ $(id -u) -eq 0 ]] || die "needs root (buildah storage, debootstrap, chroot, mount namespaces)"
missing=()
command -v buildah >/dev/null || missing+=(buildah)
command -v debootstrap >/dev/null || missing+=(debootstrap)
[[ -e /usr/share/keyrings/debian-archive-keyring.gpg ]] || missing+=(debian-archive-keyring)
command -v python3 >/dev/null || missing+=(python3)
command -v unshare >/dev/null || missing+=(util-linux)
command -v pgrep >/dev/null || missing+=(procps)
if ((${#missing[@]})); then
    log "installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
log "$(buildah --version)"

if ((FRESH)) && [[ -e $CACHE ]]; then
    log "--fresh: removing $CACHE"
    rm -rf "$CACHE"
fi
mkdir -p "$CACHE/tmp" "$CACHE/logs"
CACHE=$(cd "$CACHE" && pwd)
# containers/storage wants its run root on tmpfs (to notice reboots); one per cache dir.
RUNROOT=/run/ssp-smoke/$(printf %s "$CACHE" | sha256sum | cut -c1-12)
mkdir -p "$RUNROOT"

exec 9>"$CACHE/lock"
flock -n 9 || die "another smoke run holds $CACHE/lock"

# Leftovers of an earlier run that was killed before its trap ran.
if [[ -s $CACHE/server.pid ]]; then
    old=$(cat "$CACHE/server.pid")
    if [[ $(cat "/proc/$old/comm" 2>/dev/null) == unshare ]]; then
        log "stopping the server left by an earlier run (pid $old)"
        SERVER_PID=$old
        kill -TERM "$(pgrep -P "$old" || echo "$old")" 2>/dev/null || true
        sleep 2
        kill -KILL "$old" 2>/dev/null || true
        SERVER_PID=""
    fi
    rm -f "$CACHE/server.pid"
fi
if [[ -d $CACHE/storage ]]; then
    B umount "$CTR_NAME" >/dev/null 2>&1 || true
    B rm "$CTR_NAME" >/dev/null 2>&1 || true
    B rmi -f "$IMAGE" >/dev/null 2>&1 || true
fi

WORK=$(mktemp -d "$CACHE/tmp/work.XXXXXX")

# ------------------------------------------------------------------ 1. base image
phase base
base_key_of() {
    B inspect --type image --format '{{index .OCIv1.Config.Labels "ssp.smoke.base-key"}}' "$1" 2>/dev/null || true
}
if [[ $(base_key_of "$BASE_IMAGE") == "$BASE_KEY" ]]; then
    log "cached: $BASE_IMAGE"
else
    mirror=${SSP_SMOKE_MIRROR:-}
    if [[ -z $mirror ]]; then
        # The Debian archive this machine's apt already uses (prefer the entry for $SUITE).
        mirror=$(apt-get indextargets --format '$(RELEASE) $(REPO_URI)' 2>/dev/null |
            awk -v s="$SUITE" '$1 == s { print $2; exit }')
        [[ -n $mirror ]] || mirror=$(apt-get indextargets --format '$(RELEASE) $(REPO_URI)' 2>/dev/null |
            awk '$1 !~ /-(security|updates|backports)$/ && $2 ~ /\/debian\/?$/ { print $2; exit }')
    fi
    [[ -n $mirror ]] || die "no Debian mirror found in apt's sources; set SSP_SMOKE_MIRROR"
    if [[ -z ${http_proxy:-} ]]; then
        eval "$(apt-config shell APT_HTTP_PROXY Acquire::http::Proxy)"
        [[ -n ${APT_HTTP_PROXY:-} ]] && export http_proxy=$APT_HTTP_PROXY
    fi
    rootfs=$CACHE/base/rootfs
    rm -rf "$rootfs"
    mkdir -p "$rootfs" "$CACHE/base/debs"
    log "debootstrap $SUITE ($VARIANT + $BASE_PACKAGES)"
    if ! debootstrap --variant="$VARIANT" --include="$BASE_PACKAGES" \
        --cache-dir="$CACHE/base/debs" "$SUITE" "$rootfs" "$mirror" \
        >"$CACHE/logs/debootstrap.log" 2>&1; then
        tail -n 30 "$CACHE/logs/debootstrap.log" >&2
        die "debootstrap failed (log: $CACHE/logs/debootstrap.log)"
    fi
    # Nothing of this machine in the image: no resolver or host name, no apt lists.
    rm -rf "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/cache/apt/*.bin \
        "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/log/*.log \
        "$rootfs"/usr/share/doc/* "$rootfs"/usr/share/man/* "$rootfs"/tmp/* \
        "$rootfs"/etc/resolv.conf "$rootfs"/etc/hostname
    B rmi -f "$BASE_IMAGE" >/dev/null 2>&1 || true
    ctr=$(B from --pull=never scratch)
    B add "$ctr" "$rootfs/" / >/dev/null
    B config \
        --env PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
        --env LANG=C.UTF-8 \
        --cmd '["python3"]' \
        --label "ssp.smoke.base-key=$BASE_KEY" \
        "$ctr"
    B commit --quiet --rm "$ctr" "$BASE_IMAGE" >/dev/null
    rm -rf "$rootfs"
    [[ $(base_key_of "$BASE_IMAGE") == "$BASE_KEY" ]] || die "base image not committed"
    log "built: $BASE_IMAGE"
fi

# ------------------------------------------------------------------ 2. build
phase build
# pip inside the build gets this machine's settings as build secrets only (they are
# mounted for the RUN steps that ask for them and never stored in a layer):
#   pip.conf    the merged pip configuration, host-local paths left out
#   pip-ca.pem  the CA bundle pip is told to trust here
mkdir -p "$WORK/secrets"
chmod 700 "$WORK/secrets"
if [[ -n ${SSP_SMOKE_PIP_CONF:-} ]]; then
    cp "$SSP_SMOKE_PIP_CONF" "$WORK/secrets/pip.conf"
else
    python3 - "$WORK/secrets" <<'PY'
import configparser, os, sys
from urllib.parse import urlsplit

out = sys.argv[1]
# pip's own order, lowest precedence first; PIP_CONFIG_FILE last; then PIP_* variables.
files = [os.path.join(d, "pip", "pip.conf")
         for d in reversed(os.environ.get("XDG_CONFIG_DIRS", "/etc/xdg").split(":")) if d]
files += ["/etc/pip.conf", os.path.expanduser("~/.pip/pip.conf"),
          os.path.join(os.environ.get("XDG_CONFIG_HOME", os.path.expanduser("~/.config")),
                       "pip", "pip.conf")]
if os.environ.get("PIP_CONFIG_FILE"):
    files = [] if os.environ["PIP_CONFIG_FILE"] == os.devnull else files + [os.environ["PIP_CONFIG_FILE"]]
merged: dict[str, dict[str, str]] = {}
for f in files:
    if not os.path.isfile(f):
        continue
    cp = configparser.RawConfigParser()
    cp.read(f)
    for section in cp.sections():
        for key, value in cp.items(section):
            merged.setdefault(section, {})[key.replace("_", "-")] = value
for name, value in os.environ.items():
    if name.startswith("PIP_") and name != "PIP_CONFIG_FILE":
        merged.setdefault("global", {})[name[4:].lower().replace("_", "-")] = value

def remote(item: str) -> bool:
    return urlsplit(item).scheme in ("http", "https")

PATH_KEYS = {"cache-dir", "log", "src", "target", "prefix", "root", "client-cert",
             "report", "build-dir", "config-settings"}
LIST_KEYS = {"index-url", "extra-index-url", "find-links", "constraint", "requirement",
             "build-constraint"}
ca = None
dropped = []
result: dict[str, dict[str, str]] = {}
for section, items in merged.items():
    for key, value in items.items():
        if key == "cert":
            ca = value if os.path.isfile(value) else None
            continue
        if key in PATH_KEYS:
            dropped.append(f"{section}.{key}")
            continue
        if key in LIST_KEYS:
            kept = [v for v in value.split() if remote(v)]
            if len(kept) < len(value.split()):
                dropped.append(f"{section}.{key} (host paths)")
            if not kept:
                continue
            value = " ".join(kept)
        result.setdefault(section, {})[key] = value
if ca is None:
    for var in ("REQUESTS_CA_BUNDLE", "SSL_CERT_FILE"):
        if os.path.isfile(os.environ.get(var, "")):
            ca = os.environ[var]
            break
if ca:
    with open(ca, "rb") as src, open(os.path.join(out, "pip-ca.pem"), "wb") as dst:
        dst.write(src.read())
    result.setdefault("global", {})["cert"] = "/run/secrets/pip-ca.pem"
cp = configparser.RawConfigParser()
for section, items in result.items():
    cp.add_section(section)
    for key, value in items.items():
        cp.set(section, key, value)
with open(os.path.join(out, "pip.conf"), "w") as fh:
    cp.write(fh)
print("[smoke] pip settings for the build: "
      + (", ".join(f"{s}.{k}" for s, kv in result.items() for k in kv) or "none")
      + ("; left out: " + ", ".join(dropped) if dropped else ""), file=sys.stderr)
PY
fi
secrets=(--secret "id=pip.conf,src=$WORK/secrets/pip.conf")
[[ -f $WORK/secrets/pip-ca.pem ]] && secrets+=(--secret "id=pip-ca.pem,src=$WORK/secrets/pip-ca.pem")

build_cmd=(bud --isolation chroot --pull=never --format docker
    --build-arg "BASE_IMAGE=$BASE_IMAGE" "${secrets[@]}"
    -f "$CONTEXT/Dockerfile" -t "$IMAGE" "$CONTEXT")
log "buildah --storage-driver vfs ${build_cmd[*]}"
if ((VERBOSE)); then
    B "${build_cmd[@]}" 2>&1 | tee "$CACHE/logs/build.log" >&2
else
    if ! B "${build_cmd[@]}" >"$CACHE/logs/build.log" 2>&1; then
        tail -n 40 "$CACHE/logs/build.log" >&2
        die "image build failed (log: $CACHE/logs/build.log)"
    fi
fi

# The image config, as a bash script of arrays (Docker format: it carries HEALTHCHECK).
B inspect --type image "$IMAGE" >"$WORK/image.json"
python3 - "$WORK/image.json" >"$WORK/image.sh" <<'PY'
import json, shlex, sys

info = json.load(open(sys.argv[1]))
cfg = (info.get("Docker") or {}).get("config") or {}
oci = (info.get("OCIv1") or {}).get("config") or {}
env = cfg.get("Env") or oci.get("Env") or []
cmd = (cfg.get("Entrypoint") or []) + (cfg.get("Cmd") or [])
hc = (cfg.get("Healthcheck") or {}).get("Test") or []
ports = sorted((cfg.get("ExposedPorts") or oci.get("ExposedPorts") or {}).keys())

def arr(name, items):
    print(f"{name}=(" + " ".join(shlex.quote(i) for i in items) + ")")

arr("IMG_ENV", env)
arr("IMG_CMD", cmd)
arr("IMG_HEALTHCHECK", hc)
arr("IMG_PORTS", ports)
print("IMG_USER=" + shlex.quote(cfg.get("User") or oci.get("User") or ""))
print("IMG_WORKDIR=" + shlex.quote(cfg.get("WorkingDir") or oci.get("WorkingDir") or "/"))
PY
# shellcheck disable=SC1091
source "$WORK/image.sh"
log "image: CMD=${IMG_CMD[*]} USER=$IMG_USER WORKDIR=$IMG_WORKDIR EXPOSE=${IMG_PORTS[*]:-none}"
((${#IMG_CMD[@]})) || die "the image has no CMD"
[[ ${IMG_HEALTHCHECK[0]:-NONE} == CMD || ${IMG_HEALTHCHECK[0]:-NONE} == CMD-SHELL ]] ||
    die "the image has no HEALTHCHECK"

# ------------------------------------------------------------------ 3. run
phase run
B from --pull=never --name "$CTR_NAME" "$IMAGE" >/dev/null
MNT=$(B mount "$CTR_NAME")
MOUNTED=1
MNT=$(readlink -f "$MNT")

# USER may be uid[:gid] or names; names resolve in the image's own passwd/group.
user_part=${IMG_USER%%:*}
group_part=""
[[ $IMG_USER == *:* ]] && group_part=${IMG_USER#*:}
[[ -n $user_part ]] || die "the image has no USER (it would run as root)"
if [[ $user_part =~ ^[0-9]+$ ]]; then
    RUN_UID=$user_part
else
    RUN_UID=$(awk -F: -v u="$user_part" '$1 == u { print $3 }' "$MNT/etc/passwd")
fi
[[ -n $RUN_UID ]] || die "USER $user_part is not in the image's /etc/passwd"
passwd_line=$(awk -F: -v u="$RUN_UID" '$3 == u { print; exit }' "$MNT/etc/passwd")
if [[ -z $group_part ]]; then
    RUN_GID=$(cut -d: -f4 <<<"$passwd_line")
elif [[ $group_part =~ ^[0-9]+$ ]]; then
    RUN_GID=$group_part
else
    RUN_GID=$(awk -F: -v g="$group_part" '$1 == g { print $3 }' "$MNT/etc/group")
fi
RUN_GID=${RUN_GID:-$RUN_UID}
RUN_HOME=$(cut -d: -f6 <<<"$passwd_line")
((RUN_UID != 0)) || die "the image's USER is root"
log "image user: uid=$RUN_UID gid=$RUN_GID (${passwd_line%%:*})"

PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
# The container's environment, as `docker run -e SSP_HOST=... -e SSP_PORT=... -e SSP_WORKERS=...`
# would make it: the image's ENV, HOME from its passwd, then the overrides.
RUN_ENV=("${IMG_ENV[@]}" "HOME=${RUN_HOME:-/}" HOSTNAME=ssp-smoke
    SSP_HOST=127.0.0.1 "SSP_PORT=$PORT" "SSP_WORKERS=$WORKERS")
read -r -a extra_env <<<"${SSP_SMOKE_ENV:-}"
RUN_ENV+=("${extra_env[@]}")

# "${IN_IMAGE[@]}" CMD...: run CMD in the image root as its user, in fresh mount and pid
# namespaces (their /proc and /dev mounts vanish with them), sharing the host network.
# An array, not a function, so that `"${IN_IMAGE[@]}" ... &` makes unshare itself $!.
in_image_argv() {
    IN_IMAGE=(unshare --mount --propagation private --pid --fork --kill-child
        /bin/bash -c '
            set -e
            mnt=$1 uid=$2 gid=$3 wd=$4 ro=$5; shift 5
            if ((ro)); then  # as readOnlyRootFilesystem with an emptyDir on /tmp
                mount --bind "$mnt" "$mnt"
                mount -o remount,bind,ro "$mnt"
                mount -t tmpfs -o mode=1777,size=64m,nosuid,nodev tmpfs "$mnt/tmp"
            fi
            mount -t proc -o nosuid,nodev,noexec proc "$mnt/proc"
            mount --rbind /dev "$mnt/dev"
            mount -t tmpfs -o mode=1777,size=64m,nosuid,nodev shm "$mnt/dev/shm"
            exec env -i "${@:2:$1}" "$(command -v chroot)" --userspec="$uid:$gid" --groups="$gid" \
                "$mnt" /usr/bin/env -C "$wd" -- "${@:$1+2}"
        ' in_image "$MNT" "$RUN_UID" "$RUN_GID" "$IMG_WORKDIR" "$READONLY" \
        "${#RUN_ENV[@]}" "${RUN_ENV[@]}")
}
in_image_argv

log "starting ${IMG_CMD[*]} on 127.0.0.1:$PORT with SSP_WORKERS=$WORKERS$( ((READONLY)) && echo ', read-only root')"
"${IN_IMAGE[@]}" "${IMG_CMD[@]}" >"$CACHE/logs/server.log" 2>&1 &
SERVER_PID=$!
echo "$SERVER_PID" >"$CACHE/server.pid"

# HTTP checks from the host side of the loopback.
python3 - "$PORT" "$TIMEOUT" "$SERVER_PID" "$ANALYSIS_BODY" "$EXPECTED_L5S1_N" "$TOLERANCE" <<'PY' ||
import json, os, sys, time, urllib.error, urllib.request

port, timeout, server_pid, body, expected, tol = sys.argv[1:]
base = f"http://127.0.0.1:{port}"
expected, tol = float(expected), float(tol)

def request(method, path, data=None):
    req = urllib.request.Request(base + path, method=method, data=data,
                                 headers={"Content-Type": "application/json"} if data else {})
    try:
        with urllib.request.urlopen(req, timeout=30) as resp:
            return resp.status, resp.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read()

deadline = time.monotonic() + float(timeout)
t0 = time.monotonic()
while True:
    if not os.path.exists(f"/proc/{server_pid}"):
        sys.exit("[smoke] FAIL: the server exited before answering")
    try:
        status, _ = request("GET", "/livez")
        if status == 200:
            break
    except OSError:
        pass
    if time.monotonic() > deadline:
        sys.exit(f"[smoke] FAIL: no 200 from /livez within {timeout}s")
    time.sleep(0.25)
print(f"[smoke] /livez answered 200 after {time.monotonic() - t0:.1f}s", file=sys.stderr)

failures = []
status, raw = request("GET", "/readyz")
while status != 200 and time.monotonic() < deadline:  # readiness may lag liveness
    time.sleep(0.5)
    status, raw = request("GET", "/readyz")
print(f"[smoke] GET /readyz -> {status} {raw[:200]!r}", file=sys.stderr)
if status != 200:
    failures.append(f"/readyz answered {status}")

status, raw = request("POST", "/v1/analyses", body.encode())
print(f"[smoke] POST /v1/analyses -> {status}, {len(raw)} bytes", file=sys.stderr)
if status != 200:
    failures.append(f"POST /v1/analyses answered {status}: {raw[:500]!r}")
else:
    try:
        value = float(json.loads(raw)["low_back"]["l5s1"]["compression_n"])
    except (ValueError, KeyError, TypeError) as exc:
        failures.append(f"no low_back.l5s1.compression_n in the answer ({exc!r}): {raw[:500]!r}")
    else:
        ok = abs(value - expected) <= tol * expected
        print(f"[smoke] low_back.l5s1.compression_n = {value:.1f} N "
              f"(expected {expected:g} +/- {tol:.0%}): {'ok' if ok else 'WRONG'}", file=sys.stderr)
        if not ok:
            failures.append(f"compression_n {value} is not within {tol:.0%} of {expected}")
# the report as PDF: its font ships in the package (app/report/fonts), so it must be in
# the image, and nothing is written to the (read-only) root
status, raw = request("POST", "/v1/reports?format=pdf", body.encode())
print(f"[smoke] POST /v1/reports?format=pdf -> {status}, {len(raw)} bytes", file=sys.stderr)
if status != 200 or not raw.startswith(b"%PDF-"):
    failures.append(f"POST /v1/reports?format=pdf answered {status}: {raw[:300]!r}")
for f in failures:
    print(f"[smoke] FAIL: {f}", file=sys.stderr)
sys.exit(1 if failures else 0)
PY
    { log "server log (tail):"; tail -n 40 "$CACHE/logs/server.log" >&2; die "HTTP checks failed"; }

# Every process whose root is the image root must run as the image's user.
procs=0
bad=0
for pid in $(image_pids); do
    p=/proc/$pid
    read -r _ ruid euid suid fsuid < <(grep '^Uid:' "$p/status")
    read -r _ rgid egid sgid fsgid < <(grep '^Gid:' "$p/status")
    procs=$((procs + 1))
    rss=$(awk '/^VmRSS:/ { printf "%d MiB", $2 / 1024 }' "$p/status")
    log "process $pid ($(tr '\0' ' ' <"$p/cmdline" | cut -c1-60)): uid=$euid gid=$egid rss=$rss"
    if ((READONLY)) && ! awk '$5 == "/" && $6 ~ /^ro(,|$)/ { found = 1 } END { exit !found }' "$p/mountinfo"; then
        die "process $pid does not see a read-only root"
    fi
    for id in "$ruid" "$euid" "$suid" "$fsuid"; do [[ $id == "$RUN_UID" ]] || bad=1; done
    for id in "$rgid" "$egid" "$sgid" "$fsgid"; do [[ $id == "$RUN_GID" ]] || bad=1; done
done
((procs > 0)) || die "found no server process in the image root"
((bad == 0)) || die "a server process does not run as uid $RUN_UID / gid $RUN_GID"
if ((WORKERS > 1 && procs < WORKERS + 1)); then
    die "expected a supervisor and $WORKERS workers, found $procs processes"
fi
log "all $procs server processes run as uid $RUN_UID, gid $RUN_GID"

# The image's HEALTHCHECK, run as Docker would: in the container, with its env.
if [[ ${IMG_HEALTHCHECK[0]} == CMD-SHELL ]]; then
    hc=(/bin/sh -c "${IMG_HEALTHCHECK[1]}")
else
    hc=("${IMG_HEALTHCHECK[@]:1}")
fi
if ! "${IN_IMAGE[@]}" "${hc[@]}" >"$CACHE/logs/healthcheck.log" 2>&1; then
    cat "$CACHE/logs/healthcheck.log" >&2
    die "the image's HEALTHCHECK failed"
fi
log "HEALTHCHECK command succeeded"

# And it must be able to fail: against a port nobody listens on.
dead_port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
saved_env=("${RUN_ENV[@]}")
RUN_ENV+=("SSP_PORT=$dead_port")
in_image_argv
if "${IN_IMAGE[@]}" "${hc[@]}" >/dev/null 2>&1; then
    die "the HEALTHCHECK command succeeds even with no server on its port"
fi
RUN_ENV=("${saved_env[@]}")
in_image_argv
log "HEALTHCHECK command fails with no server listening, as it should"

log "server log (tail):"
tail -n 8 "$CACHE/logs/server.log" | sed 's/^/[smoke]   /' >&2
RESULT=0
