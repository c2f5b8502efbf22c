"""The web console's tokens through the CLI and a real daemon (docs/console.md "Tokens"): `gyrocal token
create` prints the token alone on stdout, `token list` shows it (never a hash), the tokens file
beside the journal is mode 0600 and holds SHA-256(salt || token), computed here with hashlib,
and not the token; the token survives a restart; `token revoke` empties the list; a corrupt
tokens file stops the daemon at start-up with exit 2 naming the file and the field.

usage: tokens_test.py BUILD_DIR SOURCE_DIR"""

import hashlib
import json
import os
import re
import stat
import sys

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402

TOKEN = re.compile(r"gct_([0-9a-f]{8})_[A-Za-z0-9_-]{43}")


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def main():
    build, source = sys.argv[1], sys.argv[2]
    d = Daemon(build, source)
    tokens_file = os.path.join(d.dir, "tokens.json")  # the default: the journal's folder
    try:
        d.start()
        r = d.cli("token", "create", "--name", "wall display", "--scope", "control",
                  "--operator", "Li Wei")
        lines = r.stdout.splitlines()
        check(len(lines) == 1 and TOKEN.fullmatch(lines[0]), f"create printed {r.stdout!r}")
        token = lines[0]
        token_id = TOKEN.fullmatch(token).group(1)
        check("shown once" in r.stderr, f"create said on stderr {r.stderr!r}")

        listed = d.json("token", "list")["tokens"]
        check(len(listed) == 1, f"list: {listed}")
        t = listed[0]
        check(set(t) == {"id", "name", "scope", "operator", "created_at"}, f"list fields: {t}")
        check((t["id"], t["name"], t["scope"], t["operator"]) ==
              (token_id, "wall display", "control", "Li Wei"), f"list: {t}")
        text = d.cli("token", "list").stdout
        check("wall display" in text and token_id in text and token not in text,
              f"list printed {text!r}")

        mode = stat.S_IMODE(os.stat(tokens_file).st_mode)
        check(mode == 0o600, f"tokens file mode {mode:o}")
        with open(tokens_file, "rb") as f:
            raw = f.read()
        check(token.encode() not in raw and token[13:].encode() not in raw,
              "the tokens file holds the token")
        stored = json.loads(raw)["tokens"]
        check(len(stored) == 1 and stored[0]["id"] == token_id, f"file: {stored}")
        expected = hashlib.sha256(bytes.fromhex(stored[0]["salt"]) + token.encode()).hexdigest()
        check(stored[0]["sha256"] == expected, "the stored hash is not SHA-256(salt || token)")

        r = d.cli("token", "create", "--name", "wall display", "--scope", "view", check=False)
        check(r.returncode == 1 and "invalid_state" in r.stderr and r.stdout == "",
              f"a second 'wall display': {r.returncode} {r.stdout!r} {r.stderr!r}")
        r = d.cli("token", "create", "--name", "x", "--scope", "root", check=False)
        check(r.returncode == 2, f"scope root: exit {r.returncode}")
        r = d.cli("token", "create", "--name", "x" * 65, "--scope", "view", check=False)
        check(r.returncode == 2 and "64" in r.stderr, f"65-byte name: {r.returncode} {r.stderr}")

        # The daemon reads the file again at start: the token is still there.
        check(d.term() == 0, "gyrocald did not exit 0 on SIGTERM")
        d.start()
        check([x["id"] for x in d.json("token", "list")["tokens"]] == [token_id],
              "the token did not survive a restart")

        r = d.cli("token", "revoke", "wall display")
        check("revoked" in r.stdout, f"revoke printed {r.stdout!r}")
        check(d.json("token", "list")["tokens"] == [], "list after revoke is not empty")
        check(d.cli("token", "list").stdout == "no tokens\n", "list text after revoke")
        with open(tokens_file) as f:
            check(json.load(f)["tokens"] == [], "the file still holds the token")
        r = d.cli("token", "revoke", "wall display", check=False)
        check(r.returncode == 1 and "not_found" in r.stderr, f"revoke again: {r.stderr}")
        check(token not in d.log_text(tail=None), "the daemon logged the token")

        # A corrupt file: exit 2 at start-up, naming the file and the field; --check too.
        check(d.term() == 0, "gyrocald did not exit 0 on SIGTERM")
        with open(tokens_file, "w") as f:
            f.write('{"version": 1, "tokens": [{"id": "0000abcd"}]}\n')
        for args in ([], ["--check"]):
            r = run([d.gyrocald(), "--config", d.config] + args, 60)
            check(r.returncode == 2, f"gyrocald {args} with a corrupt tokens file exited "
                  f"{r.returncode}: {r.stderr}")
            check(f"{tokens_file}: tokens[0].name: is missing" in r.stderr,
                  f"gyrocald {args} said {r.stderr!r}")
    finally:
        d.close()
    print("tokens: create, list, file of hashes, restart, revoke, corrupt file: ok")


if __name__ == "__main__":
    main()
