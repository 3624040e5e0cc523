#!/usr/bin/env python3
"""Writes the malformed-input corpus under tests/corpus/ (committed; rerun after editing).

Each case is a folder with:
  args    the spherecal arguments; {session} is the case's session/ folder (copied to a
          scratch place by the test), {out} an empty output folder, {case} the case folder
  expect  a substring stderr must contain (it names the file and the field or line)
  session/ (optional) the input session
The test (tests/corpus_test.cc) asserts for every case: exit status 2, exactly one line on
stderr containing `expect`, no file written to {out}, the input byte-for-byte unchanged.
"""
import json
import os
import shutil
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "corpus")

PROFILE = "y,z\n" + "".join(f"{x:.3f},{260 - (34.75**2 - x * x) ** 0.5:.3f}\n"
                            for x in [i * 1.5 - 30 for i in range(41)])


def base_session():
    samples = []
    for g, pose in (("x", [1180, -10, 700, 12, -3, 178]), ("y", [1180, -10, 700, 30, -3, 178])):
        for k in range(3):
            p = list(pose)
            p[0] += 10 * k
            samples.append({"id": f"{g}{k + 1:02d}", "group": g, "pose": p,
                            "profile": f"profiles/{g}{k + 1:02d}.csv"})
    return {"format": "spherecal-session/1", "name": "corpus", "units": "mm",
            "sphere": {"radius": 34.75}, "pose_convention": "kuka_xyzabc",
            "samples": samples}


CASES = []


def case(name, expect, session=None, session_text=None, profiles=None, args="calibrate {session} -o {out}/result.json",
         extra=None):
    CASES.append(dict(name=name, expect=expect, session=session, session_text=session_text,
                      profiles=profiles or {}, args=args, extra=extra or {}))


def mutate(fn):
    s = base_session()
    fn(s)
    return s


# session.json: syntax and types
case("json-garbage", "session.json:1: invalid JSON", session_text="this is not json")
case("json-truncated", "session.json:", session_text=json.dumps(base_session(), indent=1)[:200])
case("json-empty", "session.json:1: invalid JSON", session_text="")
case("json-binary", "session.json:1: invalid JSON", session_text="\x00\x01\x02\xff\xfe garbage")
case("json-top-array", "session.json: (top level): expected a JSON object", session_text="[1, 2, 3]")
case("json-nan-literal", "invalid JSON", session_text=json.dumps(base_session()).replace("34.75", "NaN"))
case("json-deep-nesting", "nesting deeper than 64 levels", session_text="[" * 100 + "]" * 100)
case("json-non-utf8", "invalid JSON", session_text=json.dumps(base_session()).replace('"corpus"', '"caf\xe9"'))
case("format-missing", "session.json: format: missing", session=mutate(lambda s: s.pop("format")))
case("format-wrong", "session.json: format: 'spherecal-session/2' is not supported",
     session=mutate(lambda s: s.update(format="spherecal-session/2")))
case("format-number", "session.json: format: expected a string, got a number", session=mutate(lambda s: s.update(format=1)))
case("units-bad", "session.json: units: 'inch' is not a unit", session=mutate(lambda s: s.update(units="inch")))
case("units-number", "session.json: units: expected a string", session=mutate(lambda s: s.update(units=1000)))
case("sphere-missing", "session.json: sphere: missing", session=mutate(lambda s: s.pop("sphere")))
case("sphere-not-object", "session.json: sphere: expected an object", session=mutate(lambda s: s.update(sphere=34.75)))
case("radius-negative", "session.json: sphere.radius: expected a positive number",
     session=mutate(lambda s: s["sphere"].update(radius=-34.75)))
case("radius-zero", "session.json: sphere.radius: expected a positive number",
     session=mutate(lambda s: s["sphere"].update(radius=0)))
case("radius-string", "session.json: sphere.radius: expected a number, got a string",
     session=mutate(lambda s: s["sphere"].update(radius="34.75")))
case("radius-huge", "session.json: sphere.radius: out of range", session=mutate(lambda s: s["sphere"].update(radius=1e300)))
case("radius-missing", "session.json: sphere.radius: missing", session=mutate(lambda s: s["sphere"].pop("radius")))
case("convention-unknown", "session.json: pose_convention: 'abb_euler' is unknown",
     session=mutate(lambda s: s.update(pose_convention="abb_euler")))
case("convention-missing", "session.json: pose_convention: missing", session=mutate(lambda s: s.pop("pose_convention")))
case("axes-three", "session.json: profile_axes: expected two axis names",
     session=mutate(lambda s: s.update(profile_axes=["x", "y", "z"])))
case("axes-same", "session.json: profile_axes: the two axes must differ",
     session=mutate(lambda s: s.update(profile_axes=["y", "y"])))
case("axes-bad-name", "session.json: profile_axes[0]: 'u' is not x, y or z",
     session=mutate(lambda s: s.update(profile_axes=["u", "z"])))
case("samples-missing", "session.json: samples: missing", session=mutate(lambda s: s.pop("samples")))
case("samples-empty", "session.json: samples: expected at least one sample", session=mutate(lambda s: s.update(samples=[])))
case("samples-object", "session.json: samples: expected an array, got an object",
     session=mutate(lambda s: s.update(samples={"a": 1})))
case("sample-not-object", "session.json: samples[2]: expected an object, got a string",
     session=mutate(lambda s: s["samples"].__setitem__(2, "x03")))
case("id-missing", "session.json: samples[0].id: missing", session=mutate(lambda s: s["samples"][0].pop("id")))
case("id-empty", "session.json: samples[1].id: expected a non-empty id", session=mutate(lambda s: s["samples"][1].update(id="")))
case("id-duplicate", "session.json: samples[3].id: 'x01' is used by an earlier sample",
     session=mutate(lambda s: s["samples"][3].update(id="x01")))
case("id-number", "session.json: samples[0].id: expected a string, got a number",
     session=mutate(lambda s: s["samples"][0].update(id=7)))
case("group-number", "session.json: samples[0].group: expected a string", session=mutate(lambda s: s["samples"][0].update(group=1)))
case("pose-missing", "session.json: samples[4].pose: missing", session=mutate(lambda s: s["samples"][4].pop("pose")))
case("pose-short", "session.json: samples[0].pose: expected 6 numbers for kuka_xyzabc, got 5",
     session=mutate(lambda s: s["samples"][0]["pose"].pop()))
case("pose-long", "session.json: samples[0].pose: expected 6 numbers for kuka_xyzabc, got 7",
     session=mutate(lambda s: s["samples"][0]["pose"].append(0)))
case("pose-string-entry", "session.json: samples[1].pose[3]: expected a number, got a string",
     session=mutate(lambda s: s["samples"][1]["pose"].__setitem__(3, "12")))
case("pose-null-entry", "session.json: samples[1].pose[0]: expected a number, got null",
     session=mutate(lambda s: s["samples"][1]["pose"].__setitem__(0, None)))
case("pose-not-array", "session.json: samples[0].pose: expected an array of numbers",
     session=mutate(lambda s: s["samples"][0].update(pose="1180 -10 700 12 -3 178")))
case("pose-huge", "session.json: samples[0].pose: translation out of range",
     session=mutate(lambda s: s["samples"][0]["pose"].__setitem__(0, 1e308)))
case("quaternion-not-unit", "session.json: samples[0].pose: quaternion norm",
     session=mutate(lambda s: (s.update(pose_convention="xyz_quat_wxyz"),
                               [x.update(pose=[0, 0, 0, 1, 0, 0, 0]) for x in s["samples"]],
                               s["samples"][0].update(pose=[0, 0, 0, 1.1, 0, 0, 0]))))
case("matrix-not-orthonormal", "session.json: samples[0].pose:",
     session=mutate(lambda s: (s.update(pose_convention="matrix"),
                               [x.update(pose=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]) for x in s["samples"]],
                               s["samples"][0].update(pose=[1, 0.1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]))))
case("matrix-last-row", "session.json: samples[1].pose:",
     session=mutate(lambda s: (s.update(pose_convention="matrix"),
                               [x.update(pose=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]) for x in s["samples"]],
                               s["samples"][1].update(pose=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]))))
case("profile-field-missing", "session.json: samples[0].profile: missing", session=mutate(lambda s: s["samples"][0].pop("profile")))
case("profile-not-found", "session.json: samples[0].profile: file 'profiles/none.csv' not found",
     session=mutate(lambda s: s["samples"][0].update(profile="profiles/none.csv")))
case("profile-dotdot", "session.json: samples[0].profile: '../secret.csv' leaves the session folder",
     session=mutate(lambda s: s["samples"][0].update(profile="../secret.csv")))
case("profile-absolute", "session.json: samples[0].profile: '/etc/hostname' is absolute",
     session=mutate(lambda s: s["samples"][0].update(profile="/etc/hostname")))
case("profile-link-outside", "session.json: samples[0].profile: 'profiles/link.csv' is a link that leaves the session folder",
     session=mutate(lambda s: s["samples"][0].update(profile="profiles/link.csv")),
     extra={"symlink": ("profiles/link.csv", "/etc/hostname")})
case("profile-is-folder", "session.json: samples[0].profile: 'profiles' is not a regular file",
     session=mutate(lambda s: s["samples"][0].update(profile="profiles")))
case("side-bad", "session.json: samples[2].side: 'left' is not a side", session=mutate(lambda s: s["samples"][2].update(side="left")))
case("side-number", "session.json: samples[2].side: expected a string", session=mutate(lambda s: s["samples"][2].update(side=1)))

# profile CSVs
case("csv-header-wrong", "profiles/x01.csv:1: header 'x,z' does not match profile_axes; expected 'y,z'",
     session=base_session(), profiles={"x01": "x,z\n1,2\n"})
case("csv-no-header", "profiles/x01.csv:1: header '1.0,2.0' does not match", session=base_session(),
     profiles={"x01": "1.0,2.0\n3,4\n"})
case("csv-three-columns", "profiles/x02.csv:3: expected 2 comma-separated values (y,z), got '1,2,3'",
     session=base_session(), profiles={"x02": "y,z\n1,2\n1,2,3\n"})
case("csv-one-column", "profiles/x02.csv:2: expected 2 comma-separated values", session=base_session(),
     profiles={"x02": "y,z\n12.5\n"})
case("csv-text-value", "profiles/y01.csv:4: column z: expected a finite number, empty or nan, got 'abc'",
     session=base_session(), profiles={"y01": "y,z\n1,2\n3,4\n5,abc\n"})
case("csv-inf", "profiles/y01.csv:2: column y: expected a finite number", session=base_session(),
     profiles={"y01": "y,z\ninf,2\n"})
case("csv-huge", "profiles/y01.csv:2: column z: 1e300 is out of range", session=base_session(),
     profiles={"y01": "y,z\n1,1e300\n"})
case("csv-empty", "profiles/x03.csv: empty file; expected a header 'y,z'", session=base_session(), profiles={"x03": ""})
case("csv-only-comments", "profiles/x03.csv: empty file", session=base_session(), profiles={"x03": "# nothing\n# here\n"})
case("csv-binary", "profiles/x03.csv:1:", session=base_session(), profiles={"x03": "\x7fELF\x02\x01\x01\x00\x00\x00binary"})
case("csv-nul-byte", "profiles/x03.csv:2: binary data (NUL byte)", session=base_session(),
     profiles={"x03": "y,z\n1,\x002\n"})
case("csv-crlf-bad-value", "profiles/y02.csv:3: column y: expected a finite number", session=base_session(),
     profiles={"y02": "y,z\r\n1,2\r\n1..5,2\r\n"})
case("csv-non-utf8", "profiles/y02.csv:2: column z:", session=base_session(), profiles={"y02": "y,z\n1,2\xe9\n"})
case("csv-semicolon", "profiles/y03.csv:1: header 'y;z' does not match", session=base_session(),
     profiles={"y03": "y;z\n1;2\n"})

# command line
case("flag-unknown", "--frobnicate", session=base_session(), args="calibrate {session} --frobnicate -o {out}/r.json")
case("flag-window-one-number", "--window: '0.6' is not LO,HI", session=base_session(),
     args="calibrate {session} --window 0.6 -o {out}/r.json")
case("flag-window-reversed", "--window: '0.9,0.6': expected 0 <= LO < HI <= 1", session=base_session(),
     args="calibrate {session} --window 0.9,0.6 -o {out}/r.json")
case("flag-window-text", "--window: 'wide' is not LO,HI", session=base_session(),
     args="calibrate {session} --window wide -o {out}/r.json")
case("flag-method-unknown", "--method: 'magic' is unknown", session=base_session(),
     args="calibrate {session} --method magic -o {out}/r.json")
case("flag-accuracy-bad", "--robot-accuracy: 'fast' is not MM,DEG", session=base_session(),
     args="calibrate {session} --robot-accuracy fast -o {out}/r.json")
case("flag-accuracy-negative", "--robot-accuracy: '-1,0.01' is not MM,DEG", session=base_session(),
     args="calibrate {session} --robot-accuracy -1,0.01 -o {out}/r.json")
case("flag-no-session", "SESSION is required", args="calibrate -o {out}/r.json")
case("flag-session-missing", "session.json: not found", args="calibrate {case}/nothing-here -o {out}/r.json")
case("flag-output-in-session", "--output: ", session=base_session(), args="calibrate {session} -o {session}/result.json")
case("flag-output-folder-missing", "does not exist", session=base_session(),
     args="calibrate {session} -o {out}/missing/r.json")
case("flag-simulate-convention", "--convention: 'abc' is unknown", args="simulate --out {out}/s --convention abc")
case("flag-simulate-axes", "--profile-axes: 'y,y' is not two different axes", args="simulate --out {out}/s --profile-axes y,y")
case("flag-simulate-outliers", "outliers: expected a fraction in [0, 0.5]", args="simulate --out {out}/s --outliers 0.9")
case("flag-simulate-units", "units: expected 'mm' or 'm'", args="simulate --out {out}/s --units inch")
case("flag-check-extra", "The following argument was not expected", session=base_session(),
     args="check {session} {session}")


def write_case(c):
    d = os.path.join(ROOT, c["name"])
    os.makedirs(d)
    with open(os.path.join(d, "args"), "w") as f:
        f.write(c["args"] + "\n")
    with open(os.path.join(d, "expect"), "w") as f:
        f.write(c["expect"] + "\n")
    if c["session"] is None and c["session_text"] is None:
        return
    s = os.path.join(d, "session")
    os.makedirs(os.path.join(s, "profiles"))
    text = c["session_text"] if c["session_text"] is not None else json.dumps(c["session"], indent=1)
    with open(os.path.join(s, "session.json"), "wb") as f:
        f.write(text.encode("latin-1"))
    for k in ("x", "y"):
        for i in range(1, 4):
            name = f"{k}{i:02d}"
            with open(os.path.join(s, "profiles", name + ".csv"), "wb") as f:
                f.write(c["profiles"].get(name, PROFILE).encode("latin-1"))
    if "symlink" in c["extra"]:
        link, target = c["extra"]["symlink"]
        os.symlink(target, os.path.join(s, link))


def main():
    if os.path.isdir(ROOT):
        shutil.rmtree(ROOT)
    os.makedirs(ROOT)
    for c in CASES:
        write_case(c)
    print(f"{len(CASES)} cases in {os.path.relpath(ROOT)}", file=sys.stderr)


if __name__ == "__main__":
    main()
