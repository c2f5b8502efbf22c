"""One version (issue 15): `gyrocal --version` and the version banner gyrocald sends on every
connection give the version of CMake's project(VERSION), which ctest passes in.

usage: version_test.py BUILD_DIR SOURCE_DIR PROJECT_VERSION"""

import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "daemon"))
from daemon_harness import Daemon, RawClient  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def main():
    build, source, version = sys.argv[1], sys.argv[2], sys.argv[3]
    check(version.count(".") == 2, f"PROJECT_VERSION '{version}' is not MAJOR.MINOR.PATCH")
    d = Daemon(build, source)
    try:
        for args in (["--version"], ["version"]):
            r = subprocess.run([d.gyrocal(), *args], capture_output=True, text=True, timeout=30)
            check(r.returncode == 0, f"gyrocal {args[0]} exited {r.returncode}: {r.stderr}")
            check(r.stdout == f"gyrocal {version}\n",
                  f"gyrocal {args[0]} says {r.stdout!r}, CMake's version is {version}")
        d.start()
        client = RawClient(d.socket)
        banner = client.banner
        client.close()
        check(banner.get("class") == "VERSION", f"the banner: {banner}")
        check(banner.get("release") == version,
              f"the banner's release is {banner.get('release')!r}, CMake's version is {version}")
        print(f"gyrocal --version, gyrocal version and the banner all say {version}")
    finally:
        d.close()


if __name__ == "__main__":
    main()
