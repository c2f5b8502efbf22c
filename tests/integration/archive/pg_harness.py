"""A scratch PostgreSQL server for the archive's tests (issue 26): `initdb` in a temporary folder
and `pg_ctl` on a free port, listening on a Unix socket in that folder only
(listen_addresses=''), so a test never touches a laboratory's server nor another test's.

initdb refuses to run as root, so when the test runs as root the server runs as the `postgres`
user (`runuser -u postgres --`) in a folder that user owns. Every wait is bounded; close() stops
the server (fast shutdown) and removes the folder.

Usage, by the archive's tests and the records' (`gyrocal records …`):

    with ScratchPostgres() as pg:
        pg.psql("SELECT 1")               # rows as lists of strings
        uri = pg.uri()                    # "postgresql:///gyrocal?host=DIR&port=PORT&user=..."
        pg.restart()                      # stop and start the same cluster (the archive's test)
        pg.migrate(build_dir)             # gyrocal-archive migrate on it

The database `gyrocal` is made by start(); the superuser is the server's own user, reached over
the socket by peer-less `trust` authentication (a scratch cluster only: initdb --auth=trust).
"""

import os
import pwd
import shutil
import socket
import subprocess
import tempfile
import time

PG_BIN = os.environ.get("GYROCAL_PG_BIN", "/usr/lib/postgresql/15/bin")
TIME_SCALE = float(os.environ.get("GYROCAL_TEST_TIME_SCALE", "1"))


def pg_available():
    """None when a scratch server can be made here, else the reason (the test then skips)."""
    for tool in ("initdb", "pg_ctl", "psql"):
        if not os.access(os.path.join(PG_BIN, tool), os.X_OK):
            return f"{os.path.join(PG_BIN, tool)} is not installed (Debian's postgresql)"
    if os.geteuid() == 0:
        try:
            pwd.getpwnam("postgres")
        except KeyError:
            return "running as root without a postgres user to run the server as"
    return None


def free_port():
    """A TCP port nobody listens on now. The server listens on a Unix socket only, but the port
    names the socket file (.s.PGSQL.PORT), so any number does; a free one keeps the names apart
    from a system cluster's."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ScratchPostgres:
    def __init__(self, database="gyrocal"):
        self.database = database
        self.dir = tempfile.mkdtemp(prefix="gyrocal-pg-")
        self.data = os.path.join(self.dir, "data")
        self.sock = os.path.join(self.dir, "sock")
        self.logfile = os.path.join(self.dir, "postgres.log")
        self.port = free_port()
        self.as_root = os.geteuid() == 0
        self.user = "postgres" if self.as_root else pwd.getpwuid(os.geteuid()).pw_name
        os.makedirs(self.sock)
        if self.as_root:
            # The server's user must own its folders, and reach them: mkdtemp makes 0700.
            pw = pwd.getpwnam("postgres")
            for path in (self.dir, self.sock):
                os.chown(path, pw.pw_uid, pw.pw_gid)
            os.chmod(self.dir, 0o755)
            os.chmod(self.sock, 0o777)  # the test (root) connects through it
        self.started = False

    def _as_server_user(self, args):
        return (["runuser", "-u", "postgres", "--"] if self.as_root else []) + args

    def _run(self, args, timeout=60, check=True):
        r = subprocess.run(self._as_server_user(args), capture_output=True, text=True,
                           timeout=timeout * TIME_SCALE)
        if check and r.returncode != 0:
            raise AssertionError(f"{' '.join(args)} exited {r.returncode}: {r.stdout}{r.stderr}"
                                 f"\n{self.log_text()}")
        return r

    def log_text(self):
        try:
            with open(self.logfile, errors="replace") as f:
                return f.read()[-4000:]
        except OSError:
            return ""

    def start(self):
        """initdb (the first time) and start the server; makes the database."""
        if not os.path.exists(self.data):
            self._run([os.path.join(PG_BIN, "initdb"), "-D", self.data, "--auth=trust",
                       "--encoding=UTF8", "--locale=C", "-U", self.user])
            self._create_database = True
        else:
            self._create_database = False
        self._start_server()
        if self._create_database:
            self.psql(f'CREATE DATABASE "{self.database}"', database="postgres")
        self.started = True
        return self

    def _start_server(self):
        options = (f"-p {self.port} -k {self.sock} -c listen_addresses='' "
                   "-c fsync=off -c synchronous_commit=off -c full_page_writes=off")
        self._run([os.path.join(PG_BIN, "pg_ctl"), "-D", self.data, "-l", self.logfile, "-w",
                   "-t", str(int(30 * TIME_SCALE)), "-o", options, "start"])

    def stop(self, mode="fast"):
        self._run([os.path.join(PG_BIN, "pg_ctl"), "-D", self.data, "-m", mode, "-w", "stop"],
                  check=False)

    def restart(self, down_s=0.0):
        """Stops the server (fast: every connection is cut), waits `down_s`, starts it again."""
        self.stop()
        if down_s:
            time.sleep(down_s)
        self._start_server()

    def close(self):
        if self.started:
            self.stop("immediate")
            self.started = False
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()

    def uri(self, database=None):
        """A libpq URI without a password: the socket folder is the host."""
        return (f"postgresql:///{database or self.database}?host={self.sock}&port={self.port}"
                f"&user={self.user}")

    def env(self):
        """PG* variables for a libpq client (psql, gyrocal-archive, gyrocal records)."""
        env = dict(os.environ)
        env.update(PGHOST=self.sock, PGPORT=str(self.port), PGUSER=self.user,
                   PGDATABASE=self.database)
        return env

    def psql(self, sql, database=None, check=True):
        """Runs `sql` with psql; returns the rows, each a list of column texts (NULL as '')."""
        r = subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-q", "-A", "-t", "-F", "\x1f",
                            "-v", "ON_ERROR_STOP=1", "-d", self.uri(database), "-c", sql],
                           capture_output=True, text=True, timeout=60 * TIME_SCALE)
        if check and r.returncode != 0:
            raise AssertionError(f"psql {sql!r} exited {r.returncode}: {r.stderr}")
        return [line.split("\x1f") for line in r.stdout.splitlines() if line != ""]

    def migrate(self, build, database=None):
        """`gyrocal-archive migrate` of the build folder `build` on this server's database (a
        scratch archive.yaml naming it, beside the cluster)."""
        config = os.path.join(self.dir, f"migrate-{database or self.database}.yaml")
        with open(config, "w") as f:
            f.write(f'database: "{self.uri(database)}"\n'
                    f'journals: [{{path: {self.dir}/none.sqlite, station: none}}]\n')
        r = subprocess.run([os.path.join(build, "archive", "gyrocal-archive"), "--config", config,
                            "migrate"], capture_output=True, text=True, timeout=60 * TIME_SCALE)
        if r.returncode != 0:
            raise AssertionError(f"gyrocal-archive migrate exited {r.returncode}: {r.stderr}")
        return r.stdout

    def scalar(self, sql, database=None):
        rows = self.psql(sql, database)
        return rows[0][0] if rows else None
