"""The night rehearsal (issue 24 item 6): the full clause 7 campaign (procedures/clause7/full.yaml)
in virtual time through gyrocald, as an operator leaving it for the night would meet it: a
cable pulled three times (the turntable link, the gyro link, the environment sensor: the sim's
`faults: link_loss` schedule), a temperature excursion during the Bs run, and a `kill -9` of
the daemon mid-campaign, restarted as systemd would. It must finish without a prompt after the
first confirm, with every reading once (indices contiguous, none twice), and with the same
results as an undisturbed run of the same station (the same seed, `run_scoped: true`), run here
through gyrocald too: every item's value, every point's values and every U equal. What may
differ are the declared deviations, which are stated: the suspensions and the excursion (the
events and the conditions recorded while they lasted), and Bs, whose 7.3 series is redone
without its warm-up (the instrument kept power, issue 24 item 1) and so is a new series: the
results declare it (flag `warm_up_kept`) and it must agree with the undisturbed Bs within U.

Why the values can be equal: with `sim.run_scoped: true` a reading depends only on its run's
key and the time since that run began (kill_test.py says why), and a disturbed run is redone
from its start, so a redone run reads what the undisturbed one read.

usage: rehearsal_test.py BUILD_DIR SOURCE_DIR"""

import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402

SPEED = 1500  # 26 444 s of station time: about 18 s of wall time undisturbed (kill_test.py)
TOTAL = 249  # the readings of full.yaml (gyrocal validate)
MOUNT = "Mount the instrument on the table face"
# Station times (s). The Bs run is 0 .. ~7800 s (the 3600 s warm-up, then 70 min of readings):
# the excursion lands in its readings, as in night_test.py. Each cable is pulled during the
# 7.5 repeats of 7.4 (~14 000 .. 23 000 s: twelve stops a repeat, each a move, a 2 s settle, a
# 1 s reading and a 60 s rest), long enough to span a request to its device: a device asked
# nothing while its link is down cannot tell (a 30 s outage of the table during a rest or a
# long spin goes unseen, as it would on a real link), so the table's is 90 s, more than a rest;
# the gyro is sampled at every stop and the environment sensor polled every `poll_s`.
EXCURSION_AT_S = 4500.0
LOSSES = [("gyro", 15000.0, 30.0), ("turntable", 17000.0, 90.0),
          ("environment", 19000.0, 30.0)]
KILL_AFTER = 150  # readings committed when the daemon is killed
SUSPENDERS = {"settle_s": 60.0, "poll_s": 5.0, "max_drift_c_h": 50.0,
              "link_settle_s": 1.0, "link_poll_s": 0.5}


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def disturbed_extra():
    losses = ", ".join(f"{{ device: {dev}, start_s: {at}, duration_s: {span} }}"
                       for dev, at, span in LOSSES)
    return ("  run_scoped: true\n"
            f"  faults: {{ temperature_excursion: {{ start_s: {EXCURSION_AT_S}, delta_c: 2.0, "
            f"ramp_s: 60, hold_s: 600 }}, link_loss: [ {losses} ] }}\n")


def campaign(build, source, extra, kill_after=None, speed=SPEED):
    """One full campaign through gyrocald: confirms the first prompt only, kills the daemon
    once after `kill_after` readings when asked; returns (results.json, events, readings,
    prompts seen after the first confirm, wall seconds)."""
    d = Daemon(build, source, station_extra=extra, speed=speed, suspenders=SUSPENDERS)
    t0 = time.time()
    try:
        d.start()
        session = d.start_session("clause7/full")
        confirmed = False
        late_prompts = []
        killed = kill_after is None
        deadline = time.time() + 240
        while True:
            s = d.status(session)
            if s["state"] == "finished":
                break
            check(s["state"] not in ("aborted", "broken"), f"session ended {s['state']}: {s}")
            check(time.time() < deadline, f"the campaign did not finish: {s}; "
                                          f"log: {d.log_text()}")
            if s["prompt"]:
                if confirmed:
                    # A prompt after the first confirm is the defect the night must not have:
                    # recorded, then confirmed, so the test reports them all at the end.
                    late_prompts.append((s["elapsed_s"], s["prompt"]))
                d.cli("confirm", session)
                confirmed = True
            if not killed and len(d.readings(session)) >= kill_after:
                d.kill9()
                print(f"kill -9 after {len(d.readings(session))} committed readings")
                d.start()
                killed = True
            time.sleep(0.05)
        out = tempfile.mkdtemp(prefix="rehearsal-export-")
        d.cli("export", session, "--out", out)
        with open(os.path.join(out, "results.json")) as f:
            results = json.load(f)
        return results, d.events(session), d.readings(session), late_prompts, time.time() - t0
    finally:
        d.close()


def values(results):
    """What the certificate states of each item (results.json's items: value, U, k, the
    statements) and of each point (E, R), with the declared deviations (the flags) left out;
    keyed "Bs.U", "points[3].E_arcsec"."""
    keep = {}

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                if k != "flags":
                    walk(v, f"{path}.{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{path}[{i}]")
        else:
            keep[path] = node

    for item in results["items"]:
        walk(item, item["id"])
    walk(results["points"], "points")
    return keep


def flag_messages(results):
    return {f"{f['code']}: {f['message']}" for f in results.get("flags", [])}


def main():
    build, source = sys.argv[1], sys.argv[2]
    t0 = time.time()
    # The undisturbed run as fast as the station can go (sim_speed 0): nothing in it is timed
    # from outside, and a reading depends on station time only (kill_test.py compares a
    # 1500x session with an as-fast-as-possible `gyrocal run` byte for byte).
    ref, ref_events, ref_rows, ref_late, ref_wall = campaign(build, source,
                                                             "  run_scoped: true\n", speed=0)
    check([i for i, _ in ref_rows] == list(range(TOTAL)), f"undisturbed readings {len(ref_rows)}")
    check(not ref_late, f"the undisturbed run prompted again: {ref_late}")
    print(f"undisturbed: {TOTAL} readings in {ref_wall:.0f} s wall")
    got, events, rows, late, wall = campaign(build, source, disturbed_extra(), KILL_AFTER)
    # ---- every reading once ----
    indices = [i for i, _ in rows]
    check(indices == list(range(TOTAL)),
          f"readings {len(indices)}: missing {sorted(set(range(TOTAL)) - set(indices))[:10]}, "
          f"twice {sorted({i for i in indices if indices.count(i) > 1})[:10]}")
    # ---- no prompt after the first confirm ----
    prompts = [e for e in events if e["kind"] == "prompt"]
    check(not late, f"prompts after the first confirm: {late}")
    check(len(prompts) == 1 and MOUNT in prompts[0]["reason"], f"prompt events {prompts}")
    # ---- the declared deviations: each cable, the excursion and the kill are in the record --
    sus = [e for e in events if e["kind"] == "suspend"]
    res = [e for e in events if e["kind"] == "resume"]
    for e in sus:
        check(e["reason"].split(" (run")[0].strip(), f"a suspend without a reason: {e}")
    reasons = " | ".join(e["reason"] for e in sus)
    for dev, _, _ in LOSSES:
        check(dev in reasons, f"no suspension names the {dev} link: {reasons}")
    check("temperature" in reasons, f"no suspension for the excursion: {reasons}")
    restarted = [e for e in res if "restarted" in e["reason"]]
    check(len(restarted) == 1, f"restart resumes {[e['reason'] for e in res]}")
    # ---- the certificate's values equal the undisturbed run's ----
    # All but Bs, exactly. Bs is the declared deviation of the excursion: its run (the 7.3
    # series) is redone from its zero after the suspension, without its warm-up (issue 24
    # item 1: the instrument kept power), so its 15 readings meet the simulated gyro's
    # correlated drift at other moments of its run (the run-scoped sim restarts the gyro's
    # noise with the run) and are another series: the first reading is the same, the rest
    # are not. What is checked of it is that the two agree within their stated U
    # (|a - b| <= sqrt(Ua^2 + Ub^2), an En of at most 1).
    a, b = values(ref), values(got)
    check(len(a) > 50, f"results.json holds too little to compare: {list(a)[:5]}")
    differ = [(k, a.get(k), b.get(k)) for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    others = [x for x in differ if not x[0].startswith("Bs.")]
    check(not others, f"{len(others)} values differ from the undisturbed run's: {others[:8]}")
    # Bs's difference is a declared deviation: the rehearsal states, as a flag of its own, that
    # the 7.3 run was redone without its warm-up and is a new series; the undisturbed run
    # states no such thing.
    kept = [f for f in flag_messages(got) if f.startswith("warm_up_kept: ")]
    check(len(kept) == 1 and "(clause 7.3) was redone" in kept[0] and "new series" in kept[0],
          f"the redone Bs series is not declared: {kept}")
    check(not [f for f in flag_messages(ref) if f.startswith("warm_up_kept: ")],
          "the undisturbed run declares a kept warm-up")
    bs_a, bs_b = a["Bs.value"], b["Bs.value"]
    en = abs(bs_a - bs_b) / (a["Bs.U"] ** 2 + b["Bs.U"] ** 2) ** 0.5
    check(en <= 1.0, f"Bs {bs_a} and {bs_b} disagree beyond their U (En {en:.2f})")
    # The declared deviations, stated: the flags only one of the runs has. Each suspension
    # is one (the results and the certificate say it, not only the journal's events), and
    # the undisturbed run has none.
    only_ref = sorted(flag_messages(ref) - flag_messages(got))
    only_got = sorted(flag_messages(got) - flag_messages(ref))
    declared = [f for f in only_got if f.startswith("suspended: ")]
    check(len(declared) == len(sus), f"{len(sus)} suspensions, declared: {declared}")
    check(not [f for f in flag_messages(ref) if f.startswith("suspended: ")],
          "the undisturbed run declares a suspension")
    for line in only_ref:
        print(f"  flag of the undisturbed run only: {line[:150]}")
    for line in only_got:
        print(f"  flag of the rehearsal only: {line[:150]}")
    print(f"  Bs: undisturbed {bs_a:.6f} deg/h (U {a['Bs.U']}), rehearsal {bs_b:.6f} deg/h "
          f"(U {b['Bs.U']}), En {en:.2f}: the series redone after the excursion without its warm-up, declared")
    print(f"rehearsal: {TOTAL} readings once, 1 prompt, {len(sus)} suspensions "
          f"({reasons}), 1 restart; {len(a) - len(differ)} of {len(a)} certificate values "
          f"equal (the {len(differ)} others Bs's), in {wall:.0f} s wall")
    print(f"rehearsal: ok in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
