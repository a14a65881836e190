"""The shipped systemd unit: sandboxed, and a private server reads its password as a
credential. With systemd-analyze at hand its offline security score must stay low;
without it, the unit is read for the options that score comes from."""
import pathlib
import shutil
import subprocess
import sys

DEPLOY = pathlib.Path(__file__).resolve().parent.parent / "deploy"
UNIT = DEPLOY / "sparring-server.service"
PRIVATE = DEPLOY / "sparring-server-private.conf"
MAX_EXPOSURE = "2.0"  # systemd's scale: 0 (locked down) to 10 (exposed); "OK" is below 4
REQUIRED = {
    "DynamicUser": "yes", "NoNewPrivileges": "yes", "ProtectSystem": "strict", "ProtectHome": "yes",
    "PrivateTmp": "yes", "PrivateDevices": "yes", "CapabilityBoundingSet": "",
    "RestrictAddressFamilies": "AF_INET AF_INET6 AF_UNIX", "SystemCallArchitectures": "native",
    "MemoryDenyWriteExecute": "yes", "RestrictNamespaces": "yes", "LockPersonality": "yes",
}


def settings(path):
    out = {}
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line[0] in "#;[" or "=" not in line:
            continue
        key, value = line.split("=", 1)
        out.setdefault(key.strip(), []).append(value.strip())
    return out


def main():
    failures = []
    unit = settings(UNIT)
    for key, value in REQUIRED.items():
        if value not in unit.get(key, []):
            failures.append(f"{UNIT.name}: {key}={value} missing")
    if not any(v.startswith("@system-service") for v in unit.get("SystemCallFilter", [])):
        failures.append(f"{UNIT.name}: no SystemCallFilter=@system-service")
    private = settings(PRIVATE)
    credentials = private.get("LoadCredential", [])
    if not any(c.startswith("password:") for c in credentials):
        failures.append(f"{PRIVATE.name}: the password is not loaded as a credential")
    if not any("${CREDENTIALS_DIRECTORY}/password" in e for e in private.get("ExecStart", [])):
        failures.append(f"{PRIVATE.name}: ExecStart does not read the credential")
    analyze = shutil.which("systemd-analyze")
    if analyze:
        run = subprocess.run([analyze, "security", "--offline=yes", f"--threshold={int(float(MAX_EXPOSURE) * 10)}",
                              "--no-pager", str(UNIT)], capture_output=True, text=True, cwd="/")
        overall = [l for l in run.stdout.splitlines() if "Overall exposure" in l]
        print(overall[0] if overall else run.stdout[-400:] + run.stderr[-400:])
        if "--offline" in run.stderr and "unrecognized" in run.stderr:
            print("systemd-analyze has no --offline: the unit was read instead")
        elif run.returncode != 0:
            failures.append(f"systemd-analyze security: exposure above {MAX_EXPOSURE} ({overall})")
    else:
        print("no systemd-analyze here: the unit was read instead")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
