#!/usr/bin/env python3
"""Writes the malformed-input corpus under tests/corpus/ (committed; rerun after editing).

Each case is a folder with:
  args    the spherecal arguments; {session} is the case's session/ folder and {input} its
          input/ folder (both copied to a scratch folder by the test), {out} an empty output
          folder, {case} the scratch folder
  expect  a substring stderr must contain (it names the file and the field or line)
  session/ (optional) the input session
  input/   (optional) the input files of `spherecal import`: a robot program or pose table and
           profiles/
The test (tests/corpus_test.cc) asserts for every case: exit status 2, exactly one line on
stderr containing `expect`, no file or folder written anywhere in the scratch folder, the input
byte-for-byte unchanged. tests/corpus/_valid/ holds the valid inputs the import cases break
(one per robot-program and profile format); the test imports each of them successfully.
Deterministic: the same script writes the same bytes. Large cases (a 2 GB file, 10^7 points,
10^5 samples, FIFOs) are made by the test at run time, not stored here.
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
                      profiles=profiles or {}, args=args, extra=extra or {}, files=None))


def mutate(fn):
    s = base_session()
    fn(s)
    return s


# session.json: syntax and types
case("json-garbage", "session.json:1: invalid JSON", session_text="this is not json")
case("json-truncated", "session.json:", session_text=json.dumps(base_session(), indent=1)[:200])
case("json-empty", "session.json:1: invalid JSON", session_text="")
case("json-binary", "session.json:1: binary data or UTF-16 text", session_text="\x00\x01\x02\xff\xfe garbage")
case("json-top-array", "session.json: (top level): expected a JSON object", session_text="[1, 2, 3]")
case("json-nan-literal", "invalid JSON", session_text=json.dumps(base_session()).replace("34.75", "NaN"))
case("json-deep-nesting", "nesting deeper than 64 levels", session_text="[" * 100 + "]" * 100)
case("json-non-utf8", "session.json:1: not UTF-8 (byte 0xE9 at column", session_text=json.dumps(base_session()).replace('"corpus"', '"caf\xe9"'))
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
case("csv-nul-byte", "profiles/x03.csv:2: binary data or UTF-16 text (a NUL byte at column 3)", session=base_session(),
     profiles={"x03": "y,z\n1,\x002\n"})
case("csv-crlf-bad-value", "profiles/y02.csv:3: column y: expected a finite number", session=base_session(),
     profiles={"y02": "y,z\r\n1,2\r\n1..5,2\r\n"})
case("csv-non-utf8", "profiles/y02.csv:2: not UTF-8 (byte 0xE9 at column 4)", session=base_session(),
     profiles={"y02": "y,z\n1,2\xe9\n"})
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
case("flag-output-twice", "--opencv-yaml: '", session=base_session(),
     args="calibrate {session} -o {out}/r.json --opencv-yaml {out}/r.json")
case("flag-output-twice-csv", "--samples-csv: '", session=base_session(),
     args="calibrate {session} -o {out}/r.json --samples-csv {out}/../out/r.json")
case("flag-report-over-result", "is the --result input; spherecal never writes over its inputs",
     session=base_session(), args="report {session} --result {input}/result.json -o {input}/result.json")
CASES[-1]["files"] = {"result.json": "{\"format\": \"spherecal-result/1\"}\n"}
case("flag-check-extra", "The following argument was not expected", session=base_session(),
     args="check {session} {session}")




# More hostile sessions: duplicated keys, numbers beyond a double, other encodings, links.
def with_text(fn):
    return fn(json.dumps(base_session(), indent=1))


case("json-duplicate-key", "session.json: units: given twice",
     session_text=with_text(lambda t: t.replace('"units": "mm",', '"units": "mm",\n "units": "mm",')))
case("json-duplicate-key-in-sample", "session.json: samples[2].pose: given twice",
     session_text=with_text(lambda t: t.replace('"profile": "profiles/x03.csv"',
                                                '"profile": "profiles/x03.csv",\n   "pose": [1, 2, 3, 4, 5, 6]')))
case("json-number-overflow", "session.json:6: invalid JSON (number 1e400 is out of range)",
     session_text=with_text(lambda t: t.replace("34.75", "1e400")))
case("json-integer-overflow", "session.json:", session_text=with_text(lambda t: t.replace("1180,", "1" + "0" * 400 + ",", 1)))
case("json-utf16", "session.json:1: UTF-16 text (byte order mark)",
     session_text=json.dumps(base_session()).encode("utf-16").decode("latin-1"))
case("json-utf16-no-bom", "session.json:1: binary data or UTF-16 text",
     session_text=json.dumps(base_session()).encode("utf-16-le").decode("latin-1"))
case("json-bom-crlf-radius-missing", "session.json: sphere.radius: missing",
     session_text="\xef\xbb\xbf" + with_text(lambda t: t.replace('"radius": 34.75', '"r": 34.75')).replace("\n", "\r\n"))
case("json-deep-object-nesting", "session.json:3: nesting deeper than 64 levels",
     session_text=with_text(lambda t: t.replace('"name": "corpus"', '"name": ' + '{"a": ' * 100 + '1' + '}' * 100)))
case("json-truncated-string", "session.json:", session_text='{"format": "spherecal-session/1", "name": "cor')
case("json-nan-pose", "session.json:", session_text=with_text(lambda t: t.replace("-10,", "NaN,", 1)))
case("json-infinity-pose", "session.json:", session_text=with_text(lambda t: t.replace("-10,", "Infinity,", 1)))
case("pose-huge-angle", "session.json: samples[0].pose: angle A out of range",
     session=mutate(lambda s: s["samples"][0]["pose"].__setitem__(3, 1e300)))
case("pose-rotvec-huge", "session.json: samples[1].pose: angle rx out of range",
     session=mutate(lambda s: (s.update(pose_convention="xyz_rotvec"),
                               [x["pose"].__setitem__(slice(3, 6), [0.1, 0.2, 3.0]) for x in s["samples"]],
                               s["samples"][1]["pose"].__setitem__(3, 1e10))))
case("radius-tiny", "session.json: sphere.radius: out of range (expected at least 0.001 mm)",
     session=mutate(lambda s: s["sphere"].update(radius=1e-300)))
case("samples-null", "session.json: samples: expected an array, got null", session=mutate(lambda s: s.update(samples=None)))
case("csv-header-only", "profiles/x02.csv: no points (only the header)", session=base_session(),
     profiles={"x02": "y,z\n"})
case("csv-all-no-return", "profiles/x02.csv: no points (only 3 no-return lines)", session=base_session(),
     profiles={"x02": "# nothing seen\ny,z\nnan,nan\n,\n-nan,1\n"})
case("csv-utf16", "profiles/x01.csv:1: UTF-16 text", session=base_session(),
     profiles={"x01": PROFILE.encode("utf-16").decode("latin-1")})
case("csv-bom-crlf-text", "profiles/y03.csv:4: column z: expected a finite number", session=base_session(),
     profiles={"y03": "\xef\xbb\xbfy,z\r\n1,2\r\n3,4\r\n5,six\r\n"})
case("profile-link-loop", "session.json: samples[0].profile: 'profiles/loop.csv' is a broken link or a link loop",
     session=mutate(lambda s: s["samples"][0].update(profile="profiles/loop.csv")),
     extra={"symlink": ("profiles/loop.csv", "loop.csv")})
case("profile-link-broken", "session.json: samples[1].profile: 'profiles/gone.csv' is a broken link",
     session=mutate(lambda s: s["samples"][1].update(profile="profiles/gone.csv")),
     extra={"symlink": ("profiles/gone.csv", "nowhere.csv")})
case("profile-shared-dotdot-inside", "session.json: samples[0].profile: 'profiles/../profiles/x01.csv' leaves the session folder",
     session=mutate(lambda s: s["samples"][0].update(profile="profiles/../profiles/x01.csv")))

# Read limits on the command line: nonsense values, and limits that a valid input exceeds.
case("flag-max-points-zero", "--max-points: '0' is not a whole number from 1 to", session=base_session(),
     args="calibrate {session} --max-points 0 -o {out}/r.json")
case("flag-max-samples-negative", "--max-samples", session=base_session(),
     args="check {session} --max-samples -5")
case("flag-max-nesting-text", "--max-nesting: 'deep' is not a whole number", session=base_session(),
     args="check {session} --max-nesting deep")
case("flag-max-file-mib-nan", "--max-file-mib: 'nan' is not a size in MiB", session=base_session(),
     args="check {session} --max-file-mib nan")
case("flag-max-profile-mib-zero", "--max-profile-mib: '0' is not a size in MiB", session=base_session(),
     args="report {session} --max-profile-mib 0 -o {out}/r.png")
case("flag-max-points-exponent", "--max-points: '1e12' is not a whole number", session=base_session(),
     args="check {session} --max-points 1e12")
case("limit-points", "profiles/x01.csv:12: more than 10 points, the limit (raise it with --max-points)",
     session=base_session(), args="calibrate {session} --max-points 10 -o {out}/r.json")
case("limit-samples", "session.json: samples: 6 samples exceed the limit of 5 (raise it with --max-samples)",
     session=base_session(), args="check {session} --max-samples 5")
case("limit-nesting", "session.json:5: nesting deeper than 1 level, the limit (raise it with --max-nesting)",
     session=base_session(), args="check {session} --max-nesting 1")
case("limit-file-mib", "exceeds the limit of 105 bytes (raise it with --max-file-mib)",
     session=base_session(), args="calibrate {session} --max-file-mib 0.0001 -o {out}/r.json")
case("limit-profile-mib", "profiles/x01.csv: 626 bytes exceeds the limit of 105 bytes (raise it with --max-profile-mib)",
     session=base_session(), args="check {session} --max-profile-mib 0.0001")
case("limit-report", "more than 5 points, the limit (raise it with --max-points)", session=base_session(),
     args="report {session} --max-points 5 -o {out}/r.png")
case("limit-gui-screenshot", "samples: 6 samples exceed the limit of 2 (raise it with --max-samples)",
     session=base_session(), args="gui {session} --max-samples 2 --screenshot {out}/g.png")

# ---------------------------------------------------------------------------------------------
# `spherecal import`: robot programs, pose tables and OpenCV/CSV profiles. Each case's input/
# folder holds poses.EXT and profiles/; the valid inputs these cases break are in BASES (and
# tests/corpus/_valid/, which the test imports successfully).

N_POSES = 6


def pose_values(i):
    """x, y, z (mm), and a group index: two flange orientations, three translations each."""
    return 1180.0 + 10.0 * (i % 3), -10.0, 700.0, i // 3


def fanuc_text(n=N_POSES):
    s = "/PROG  SPHERE_CAL\n/ATTR\nCOMMENT\t\t= \"corpus\";\nLINE_COUNT\t= %d;\n/MN\n" % n
    s += "".join(f"   {i + 1}:L P[{i + 1}] 100mm/sec FINE    ;\n" for i in range(n))
    s += "/POS\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        s += (f"P[{i + 1}]{{\n   GP1:\n\tUF : 0, UT : 0,\t\tCONFIG : 'N U T, 0, 0, 0',\n"
              f"\tX = {x:9.3f}  mm,\tY = {y:9.3f}  mm,\tZ = {z:9.3f}  mm,\n"
              f"\tW = {180.0:9.3f} deg,\tP = {20.0 * g:9.3f} deg,\tR = {90.0:9.3f} deg\n}};\n")
    return s + "/END\n"


def kuka_text(n=N_POSES):
    s = "&ACCESS RVP\n&REL 3\nDEFDAT  SPHERE_CAL\n; corpus\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        s += (f"DECL E6POS XP{i + 1}={{X {x:.1f},Y {y:.1f},Z {z:.1f},A {12.0 + 18.0 * g:.1f},"
              f"B -3.0,C 178.0,S 6,T 27,E1 0.0,E2 0.0}}\n"
              f"DECL FDAT FP{i + 1}={{TOOL_NO 0,BASE_NO 0,IPO_FRAME #BASE,POINT2[] \" \"}}\n")
    return s + "ENDDAT\n"


QUATS = ["0.707107,0,0.707107,0", "0.5,0.5,0.5,0.5"]


def abb_text(n=N_POSES):
    s = "MODULE SphereCal\n  ! corpus\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        s += (f"  CONST robtarget p{i + 1}:=[[{x:.2f},{y:.2f},{z:.2f}],[{QUATS[g]}],"
              f"[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n")
    s += "  PROC main()\n"
    s += "".join(f"    MoveL p{i + 1}, v100, fine, tool0;\n" for i in range(n))
    return s + "  ENDPROC\nENDMODULE\n"


def ur_text(n=N_POSES):
    s = "def sphere_cal():\n  # corpus\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        s += (f"  global Waypoint_{i + 1}_p=p[{x / 1000:.3f}, {y / 1000:.3f}, {z / 1000:.3f}, "
              f"{[0.0, 1.2][g]}, {[3.1415926535, -1.2][g]}, 0.0]\n")
    s += "".join(f"  movel(Waypoint_{i + 1}_p, a=1.2, v=0.25)\n" for i in range(n))
    return s + "end\n"


def rtde_text(n=N_POSES):
    cols = ["timestamp"] + [f"actual_TCP_pose_{k}" for k in range(6)] + ["actual_q_0"]
    s = " ".join(cols) + "\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        r = [[0.0, 3.1415926535, 0.0], [1.2, -1.2, 0.0]][g]
        s += " ".join([f"{1736935200 + i}.001", f"{x / 1000:.3f}", f"{y / 1000:.3f}",
                       f"{z / 1000:.3f}"] + [str(v) for v in r] + ["0.1"]) + "\n"
    return s


def posecsv_text(n=N_POSES):
    s = "# exported from the cell PC\nid,x [mm],y,z,A [deg],B,C,config\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        s += f"P{i + 1},{x},{y},{z},{12.0 + 18.0 * g},-3.0,178.0,S 6 T 27\n"
    return s


def quatcsv_text(n=N_POSES):
    s = "name;x;y;z;qw;qx;qy;qz\n"
    for i in range(n):
        x, y, z, g = pose_values(i)
        s += f"\"P {i + 1}\";{x};{y};{z};" + QUATS[g].replace(",", ";") + "\n"
    return s


PROFILE_POINTS = [(k * 1.5 - 30, 260 - (34.75 ** 2 - (k * 1.5 - 30) ** 2) ** 0.5) for k in range(41)]


def profile_csv():
    return "y,z\n" + "".join(f"{a:.3f},{b:.3f}\n" for a, b in PROFILE_POINTS)


def profile_yaml():
    data = ", ".join(f"0., {a:.3f}, {b:.3f}" for a, b in PROFILE_POINTS[:12])
    return ("%YAML:1.0\n---\n# SLP-2000 profile, sensor frame, mm\nsensor: \"SLP-2000\"\n"
            "profile: !!opencv-matrix\n   rows: 12\n   cols: 3\n   dt: d\n   data: [ " + data + " ]\n")


def profile_xml():
    data = " ".join(f"0. {a:.3f} {b:.3f}" for a, b in PROFILE_POINTS[:12])
    return ("<?xml version=\"1.0\"?>\n<opencv_storage>\n<!-- profile, mm -->\n"
            "<profile type_id=\"opencv-matrix\">\n  <rows>12</rows>\n  <cols>3</cols>\n"
            "  <dt>d</dt>\n  <data>\n    " + data + "</data></profile>\n</opencv_storage>\n")


# name -> (poses file name, text function); the profiles are CSV unless the case says otherwise.
POSE_FORMATS = {
    "fanuc": ("poses.ls", fanuc_text),
    "kuka": ("poses.dat", kuka_text),
    "abb": ("poses.mod", abb_text),
    "ur": ("poses.script", ur_text),
    "rtde": ("rtde_log.csv", rtde_text),
    "posecsv": ("poses.csv", posecsv_text),
    "quatcsv": ("poses.csv", quatcsv_text),
}
PROFILE_FORMATS = {"csv": (".csv", profile_csv), "yaml": (".yaml", profile_yaml),
                   "xml": (".xml", profile_xml)}


def import_files(pose_format="kuka", profile_format="csv", poses=None, profiles=None):
    """The input/ files: poses (text or bytes) in pose_format's file, N_POSES profiles."""
    pose_name, pose_fn = POSE_FORMATS[pose_format]
    ext, profile_fn = PROFILE_FORMATS[profile_format]
    files = {pose_name: pose_fn() if poses is None else poses}
    for i in range(N_POSES):
        files[f"profiles/p{i + 1}{ext}"] = profile_fn()
    for name, text in (profiles or {}).items():
        files["profiles/" + name] = text
    return files


def sub(text, old, new, count=1):
    assert old in text, (old, text[:200])
    return text.replace(old, new, count)


def bom_crlf(text):
    return "\ufeff" + text.replace("\n", "\r\n")


GARBAGE = bytes((i * 73 + 41) % 256 for i in range(1500))  # deterministic binary garbage


IMPORT_ARGS = "import --poses {input}/%s --profiles {input}/profiles --radius 34.75 --out {out}/session"


def import_case(name, expect, pose_format="kuka", profile_format="csv", poses=None, profiles=None,
                extra_args="", files=None, poses_arg=None, profiles_arg="{input}/profiles",
                radius="34.75", out="{out}/session"):
    args = (f"import --poses {poses_arg or '{input}/' + POSE_FORMATS[pose_format][0]} "
            f"--profiles {profiles_arg} --radius {radius} --out {out}" +
            (" " + extra_args if extra_args else ""))
    CASES.append(dict(name=name, expect=expect, session=None, session_text=None, profiles={},
                      args=args, extra={},
                      files=files or import_files(pose_format, profile_format, poses, profiles)))


# FANUC TP listings.
F = fanuc_text()
import_case("fanuc-truncated", "poses.ls:34: P[4]: expected '}' closing the position", "fanuc",
            poses=F[:F.index("P[4]{") + 60])
import_case("fanuc-binary", "poses.ls:1: binary data (a NUL byte at column 32)", "fanuc", poses=GARBAGE)
import_case("fanuc-non-utf8", "poses.ls:28: not UTF-8 (byte 0xE9 at column 9)", "fanuc",
            poses=sub(F, "X =  1200.000", "X =  12\xe900.000").encode("latin-1"))
import_case("fanuc-nan", "poses.ls:16: P[1] X: expected a number, got 'nan'", "fanuc",
            poses=sub(F, "X =  1180.000", "X = nan"))
import_case("fanuc-inf", "poses.ls:22: P[2] Y: expected a number, got 'inf'", "fanuc",
            poses=sub(F, "Y =   -10.000", "Y = inf", 2).replace("Y = inf", "Y =   -10.000", 1))
import_case("fanuc-huge", "poses.ls:13: P[1]: translation out of range (|value| <= 10 km expected)", "fanuc",
            poses=sub(F, "X =  1180.000", "X = 1e300"))
import_case("fanuc-huge-angle", "poses.ls:13: P[1]: angle W out of range (|W| <= 10000 deg expected)", "fanuc",
            poses=sub(F, "W =   180.000", "W = 1e200"))
import_case("fanuc-missing-field", "poses.ls:13: P[1]: missing R", "fanuc",
            poses=sub(F, ",\tR =    90.000 deg\n", "\n"))
import_case("fanuc-duplicate-field", "poses.ls:16: P[1] X is given twice", "fanuc",
            poses=sub(F, "Y =   -10.000  mm", "X =   -10.000  mm"))
import_case("fanuc-duplicate-position", "poses.ls:19: P[1] is declared twice (first at line 13)",
            "fanuc", poses=sub(F, "P[2]{", "P[1]{"))
import_case("fanuc-joint", "poses.ls:16: P[1] is in joint representation (J1)", "fanuc",
            poses=sub(F, "X =  1180.000  mm", "J1 =  10.000 deg"))
import_case("fanuc-bad-unit", "poses.ls:16: P[1] Z: expected the unit mm, got 'in'", "fanuc",
            poses=sub(F, "Z =   700.000  mm", "Z =   700.000  in"))
import_case("fanuc-undeclared", "poses.ls:8: P[9] is moved to but not declared", "fanuc",
            poses=sub(F, "3:L P[3]", "3:L P[9]"))
import_case("fanuc-no-pos", "poses.ls: no /POS section", "fanuc", poses=F[:F.index("/POS")])
import_case("fanuc-frames-differ", "poses.ls:31: P[4] is in 'UF 1, UT 0' but P[1] (line 13) is in 'UF 0, UT 0'", "fanuc",
            poses=F.replace("UF : 0", "UF : 1").replace("UF : 1", "UF : 0", 3))
import_case("fanuc-bom-crlf-missing-gp1", "poses.ls:25: P[3]: no GP1 (robot group) data", "fanuc",
            poses=bom_crlf(sub(F, "P[3]{\n   GP1:", "P[3]{\n   GP2:")))
import_case("fanuc-count-mismatch", "poses.ls: 7 poses but 6 profile files", "fanuc",
            poses=fanuc_text(7))
# KUKA data lists.
K = kuka_text()
import_case("kuka-truncated", "poses.dat:15: XP6: expected", "kuka", poses=K[:K.rindex("DECL E6POS") + 40])
import_case("kuka-binary", "poses.dat:2: binary data (a NUL byte at column 32)", "kuka", poses=b"DEFDAT X\n" + GARBAGE)
import_case("kuka-non-utf8", "poses.dat:5: not UTF-8", "kuka",
            poses=sub(K, "XP1=", "XP\xfc1=").encode("latin-1"))
import_case("kuka-nan", "poses.dat:7: XP2: X is not a number", "kuka", poses=sub(K, "X 1190.0", "X nan"))
import_case("kuka-inf", "poses.dat:9: XP3 Y: expected a number, got '1e999'", "kuka",
            poses=sub(K, "X 1200.0,Y -10.0", "X 1200.0,Y 1e999"))
import_case("kuka-huge", "poses.dat:5: XP1: translation out of range", "kuka",
            poses=sub(K, "Z 700.0", "Z 9.9e307"))
import_case("kuka-huge-angle", "poses.dat:5: XP1: angle A out of range", "kuka",
            poses=sub(K, "A 12.0", "A 1e20"))
import_case("kuka-missing-field", "poses.dat:11: XP4: missing C", "kuka",
            poses=sub(K, "Z 700.0,A 30.0,B -3.0,C 178.0", "Z 700.0,A 30.0,B -3.0"))
import_case("kuka-duplicate-field", "poses.dat:5: XP1: X is given twice", "kuka",
            poses=sub(K, "Y -10.0", "X -10.0"))
import_case("kuka-duplicate-name", "poses.dat:7: XP1 is declared twice (first at line 5)", "kuka",
            poses=sub(K, "XP2=", "XP1="))
import_case("kuka-string-value", "poses.dat:9: XP3: Z is not a number", "kuka",
            poses=bom_crlf(sub(K, "X 1200.0,Y -10.0,Z 700.0", "X 1200.0,Y -10.0,Z '700'")))
import_case("kuka-only-joints", "poses.dat: no poses found", "kuka",
            poses="DEFDAT SPHERE\n" + "".join(
                f"DECL E6AXIS XJ{i}={{A1 0.0,A2 -90.0,A3 90.0,A4 0.0,A5 0.0,A6 {i}.0}}\n"
                for i in range(6)) + "ENDDAT\n")
import_case("kuka-empty", "poses.dat: no poses found", "kuka", poses="")
# ABB RAPID modules.
A = abb_text()
import_case("abb-truncated", "poses.mod:7: p5: expected", "abb", poses=A[:A.index("p5:=") + 30])
import_case("abb-binary", "poses.mod:2: binary data (a NUL byte at column 1)", "abb", poses=b"MODULE X\n\x00" + GARBAGE)
import_case("abb-non-utf8", "poses.mod:2: not UTF-8", "abb",
            poses=sub(A, "! corpus", "! Kalibrierkugel \xd8 50 mm").encode("latin-1"))
import_case("abb-non-unit-quaternion", "poses.mod:4: p2: quaternion norm", "abb",
            poses=sub(A, "[0.707107,0,0.707107,0]", "[1.2,0,0.707107,0]", 2).replace(
                "[1.2,0,0.707107,0]", "[0.707107,0,0.707107,0]", 1))
import_case("abb-zero-quaternion", "poses.mod:6: p4: quaternion norm", "abb",
            poses=sub(A, "[0.5,0.5,0.5,0.5]", "[0,0,0,0]"))
import_case("abb-nan", "poses.mod:3: p1: expected a number, got 'nan'", "abb",
            poses=sub(A, "[[1180.00,", "[[nan,"))
import_case("abb-huge", "poses.mod:3: p1: translation out of range", "abb",
            poses=sub(A, "[[1180.00,", "[[9E9,"))
import_case("abb-short-robtarget", "poses.mod:5: p3: expected a robtarget", "abb",
            poses=sub(A, "[[1200.00,-10.00,700.00]", "[[1200.00,-10.00]"))
import_case("abb-duplicate-name", "poses.mod:4: p1 is declared twice (first at line 3)", "abb",
            poses=sub(A, "robtarget p2:", "robtarget p1:"))
import_case("abb-array-size", "poses.mod:3: pts: declared with 3 elements, given 2", "abb",
            poses=sub(A, "  CONST robtarget p1:", "  CONST robtarget pts{3}:=[[[1,2,3],[1,0,0,0],"
                      "[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]],[[4,5,6],[1,0,0,0],[0,0,0,0],"
                      "[9E9,9E9,9E9,9E9,9E9,9E9]]];\n  CONST robtarget p1:"))
import_case("abb-bom-crlf-unterminated-string", "poses.mod:10: unterminated string", "abb",
            poses=bom_crlf(sub(A, "  PROC main()\n", "  PROC main()\n    TPWrite \"start;\n")))
# Universal Robots scripts.
U = ur_text()
import_case("ur-truncated", "poses.script:8: Waypoint_6_p: expected", "ur", poses=U[:U.index("Waypoint_6_p=") + 30])
import_case("ur-binary", "poses.script:1: binary data (a NUL byte at column 32)", "ur", poses=GARBAGE)
import_case("ur-non-utf8", "poses.script:2: not UTF-8", "ur",
            poses=sub(U, "# corpus", "# Kalibrierung \xe0 la sph\xe8re").encode("latin-1"))
import_case("ur-five-numbers", "poses.script:4: Waypoint_2_p: expected p[x, y, z, rx, ry, rz] (6 numbers), got 5",
            "ur", poses=sub(U, "p[1.190, -0.010, 0.700, 0.0,", "p[1.190, -0.010, 0.700,"))
import_case("ur-nan", "poses.script:5: Waypoint_3_p: expected a number, got 'nan'", "ur",
            poses=sub(U, "p[1.200,", "p[nan,"))
import_case("ur-huge", "poses.script:3: Waypoint_1_p: translation out of range", "ur",
            poses=sub(U, "p[1.180,", "p[1e300,"))
import_case("ur-huge-rotation", "poses.script:3: Waypoint_1_p: angle rx out of range", "ur",
            poses=sub(U, "p[1.180, -0.010, 0.700, 0.0,", "p[1.180, -0.010, 0.700, 1e12,"))
import_case("ur-duplicate-name", "poses.script:4: Waypoint_1_p is declared twice (first at line 3)", "ur",
            poses=sub(U, "Waypoint_2_p=", "Waypoint_1_p="))
import_case("ur-bom-crlf-unbalanced", "poses.script:7: Waypoint_4_p: expected ']', got 'global'", "ur",
            poses=bom_crlf(sub(U, "1.2, -1.2, 0.0]", "1.2, -1.2, 0.0")))
# Universal Robots RTDE logs.
R = rtde_text()
import_case("rtde-truncated", "rtde_log.csv:7: expected 8 fields (as the header), got 3", "rtde",
            poses=R[:R.rindex("\n", 0, len(R) - 1) + 25])
import_case("rtde-nan", "rtde_log.csv:3: column actual_TCP_pose_0: expected a number, got 'nan'", "rtde",
            poses=sub(R, " 1.190 ", " nan "))
import_case("rtde-inf", "rtde_log.csv:4: column actual_TCP_pose_1: expected a number, got 'inf'", "rtde",
            poses=sub(R, "1.200 -0.010", "1.200 inf"))
import_case("rtde-huge", "rtde_log.csv:2: pose_1: translation out of range", "rtde",
            poses=sub(R, " 1.180 ", " 1e300 "))
import_case("rtde-duplicate-column", "rtde_log.csv:1: column 'actual_TCP_pose_2' appears twice", "rtde",
            poses=sub(R, "actual_q_0", "actual_TCP_pose_2"))
import_case("rtde-missing-column", "rtde_log.csv:1: header", "rtde",
            poses=sub(R, "actual_TCP_pose_5", "actual_TCP_pose_6"))
import_case("rtde-binary", "rtde_log.csv:8: binary data (a NUL byte at column 1)", "rtde", poses=R.encode() + b"\x00\x01\x02" + GARBAGE)
# Generic pose tables.
P = posecsv_text()
Q = quatcsv_text()
import_case("posecsv-text-value", "poses.csv:5: column z: expected a number, got '7OO'", "posecsv",
            poses=sub(P, "P3,1200.0,-10.0,700.0", "P3,1200.0,-10.0,7OO"))
import_case("posecsv-missing-field", "poses.csv:4: expected 8 fields (as the header), got 7", "posecsv",
            poses=sub(P, "P2,1190.0,-10.0,700.0,", "P2,1190.0,-10.0,"))
import_case("posecsv-duplicate-id", "poses.csv:5: P1 is declared twice (first at line 3)", "posecsv",
            poses=sub(P, "P3,", "P1,"))
import_case("posecsv-duplicate-column", "poses.csv:2: column 'x' appears twice", "posecsv",
            poses=sub(P, "config", "x"))
import_case("posecsv-unknown-convention", "poses.csv:2: header", "posecsv",
            poses=sub(P, "A [deg],B,C", "U,V,W"))
import_case("posecsv-ambiguous-rotvec", "poses.csv:2: columns x,y,z,rx,ry,rz are", "posecsv",
            poses=sub(P, "A [deg],B,C", "rx,ry,rz"))
import_case("posecsv-header-only", "poses.csv: no poses found", "posecsv",
            poses=P[:P.index("P1,")])
import_case("posecsv-empty", "poses.csv: empty file", "posecsv", poses="")
import_case("posecsv-non-utf8", "poses.csv:5: not UTF-8", "posecsv",
            poses=sub(P, "P3,", "P\xe93,").encode("latin-1"))
import_case("posecsv-huge", "poses.csv:3: P1: translation out of range", "posecsv",
            poses=sub(P, "P1,1180.0", "P1,1e300"))
import_case("posecsv-huge-angle", "poses.csv:3: P1: angle A out of range", "posecsv",
            poses=sub(P, "P1,1180.0,-10.0,700.0,12.0", "P1,1180.0,-10.0,700.0,1e300"))
import_case("posecsv-bom-crlf-units", "poses.csv:2: column x: unit 'in' is not mm or m", "posecsv",
            poses=bom_crlf(sub(P, "x [mm]", "x [in]")))
import_case("quatcsv-non-unit", "poses.csv:3: P 2: quaternion norm", "quatcsv",
            poses=sub(Q, "\"P 2\";1190.0;-10.0;700.0;0.707107", "\"P 2\";1190.0;-10.0;700.0;1.707107"))
import_case("quatcsv-nan-quaternion", "poses.csv:5: column qx: expected a number, got 'NaN'", "quatcsv",
            poses=sub(Q, "0.5;0.5;0.5;0.5", "0.5;NaN;0.5;0.5"))
import_case("matrixcsv-not-orthonormal", "poses.csv:2: pose_1:", "posecsv",
            poses="m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33\n" + "".join(
                f"{1 + 0.2 * (i == 0)},0,0,{1180 + i},0,1,0,-10,0,0,1,700,0,0,0,1\n" for i in range(6)))
# OpenCV FileStorage and CSV profiles (poses: the KUKA data list).
Y = profile_yaml()
X = profile_xml()
C = profile_csv()
import_case("yaml-truncated", "profiles/p3.yaml:", profile_format="yaml",
            profiles={"p3.yaml": Y[:Y.index("data:") + 40]})
import_case("yaml-binary", "profiles/p2.yaml:1: not UTF-8 (byte 0xBB at column 3)", profile_format="yaml",
            profiles={"p2.yaml": GARBAGE})
import_case("yaml-non-utf8", "profiles/p2.yaml:3: not UTF-8", profile_format="yaml",
            profiles={"p2.yaml": sub(Y, "mm", "\xb5m").encode("latin-1")})
import_case("yaml-inf", "profiles/p4.yaml: node 'profile' row 0: inf is not a finite number", profile_format="yaml",
            profiles={"p4.yaml": sub(Y, "0., -30.000", "0., .Inf")})
import_case("yaml-huge", "profiles/p4.yaml: node 'profile' row 1: 1e+300 is out of range", profile_format="yaml",
            profiles={"p4.yaml": sub(Y, "0., -28.500", "0., 1e300")})
import_case("yaml-empty-matrix", "profiles/p5.yaml: node 'profile': no points", profile_format="yaml",
            profiles={"p5.yaml": "%YAML:1.0\n---\nprofile: !!opencv-matrix\n   rows: 0\n   cols: 3\n   dt: d\n   data: [ ]\n"})
import_case("yaml-all-nan", "profiles/p5.yaml: node 'profile': no points", profile_format="yaml",
            profiles={"p5.yaml": "%YAML:1.0\nprofile:\n  - [ .Nan, .Nan, .Nan ]\n  - [ 0., .Nan, 1. ]\n"})
import_case("yaml-data-count", "profiles/p1.yaml: node 'profile': a 13x3 matrix of d needs 39 values; data has 36",
            profile_format="yaml", profiles={"p1.yaml": sub(Y, "rows: 12", "rows: 13")})
import_case("yaml-enormous-rows", "profiles/p1.yaml: node 'profile': a 2000000000x3 matrix of d needs 6000000000 values",
            profile_format="yaml",
            profiles={"p1.yaml": sub(Y, "rows: 12", "rows: 2000000000")})
import_case("yaml-four-columns", "profiles/p1.yaml: node 'profile': a 9x4 matrix", profile_format="yaml",
            profiles={"p1.yaml": sub(Y, "rows: 12\n   cols: 3", "rows: 9\n   cols: 4")})
import_case("yaml-string-data", "profiles/p6.yaml: node 'profile': data element 4", profile_format="yaml",
            profiles={"p6.yaml": sub(Y, "0., -28.500", "0., abc")})
import_case("yaml-two-nodes", "profiles/p6.yaml: several nodes could hold the profile", profile_format="yaml",
            profiles={"p6.yaml": sub(Y, "profile:", "scan:") + "other: [1, 2, 3]\n"})
import_case("yaml-duplicate-key", "profiles/p6.yaml:", profile_format="yaml",
            profiles={"p6.yaml": Y + "profile: [1, 2, 3]\n"})
import_case("yaml-deep-nesting", "profiles/p3.yaml:2: nesting deeper than 64 levels", profile_format="yaml",
            profiles={"p3.yaml": "%YAML:1.0\nprofile: " + "[" * 100 + "]" * 100 + "\n"})
import_case("yaml-bom-crlf-mixed-sequence", "profiles/p2.yaml: node 'profile' element 1: expected 3 numbers like element 0",
            profile_format="yaml",
            profiles={"p2.yaml": bom_crlf("%YAML:1.0\n---\nprofile:\n  - [ 0., 1., 200. ]\n  - [ 0., 2. ]\n")})
import_case("yaml-empty-file", "profiles/p2.yaml: empty file", profile_format="yaml", profiles={"p2.yaml": ""})
import_case("xml-truncated", "profiles/p3.xml:", profile_format="xml", profiles={"p3.xml": X[:X.index("<data>") + 30]})
import_case("xml-unclosed-tag", "profiles/p3.xml:", profile_format="xml", profiles={"p3.xml": sub(X, "</data>", "")})
import_case("xml-data-count", "profiles/p2.xml: node 'profile': a 14x3 matrix of d needs 42 values; data has 36",
            profile_format="xml", profiles={"p2.xml": sub(X, "<rows>12", "<rows>14")})
import_case("xml-binary", "profiles/p2.xml:2: binary data or UTF-16 text (a NUL byte at column 17)", profile_format="xml",
            profiles={"p2.xml": b"<?xml version=\"1.0\"?>\n<opencv_storage>\x00\x01" + GARBAGE})
import_case("xml-non-utf8", "profiles/p2.xml:3: not UTF-8", profile_format="xml",
            profiles={"p2.xml": sub(X, "profile, mm", "Kugelprofil \xd8 50").encode("latin-1")})
import_case("xml-entity", "profiles/p1.xml:", profile_format="xml",
            profiles={"p1.xml": "<?xml version=\"1.0\"?>\n<!DOCTYPE a [<!ENTITY e \"eeeeeeeeee\">]>\n"
                      "<opencv_storage><profile>&e;&e;&e;</profile></opencv_storage>\n"})
import_case("xml-bom-crlf-nan-huge", "profiles/p4.xml: node 'profile' row 2: -1e+20 is out of range",
            profile_format="xml", profiles={"p4.xml": bom_crlf(sub(X, "0. -27.000", "0. -1e20"))})
import_case("profile-csv-four-columns", "profiles/p2.csv:1: expected 2 or 3 columns",
            profiles={"p2.csv": "x,y,z,w\n1,2,3,4\n"})
import_case("profile-csv-text", "profiles/p2.csv:4: column 2: expected a number, empty or nan, got 'abc'",
            profiles={"p2.csv": "y,z\n1,2\n3,4\n5,abc\n"})
import_case("profile-csv-inf", "profiles/p2.csv:2: column 1: expected a number, empty or nan, got 'inf'",
            profiles={"p2.csv": "y,z\ninf,2\n"})
import_case("profile-csv-huge", "profiles/p2.csv:2: 1e+300 is out of range", profiles={"p2.csv": "y,z\n1e300,2\n"})
import_case("profile-csv-header-only", "profiles/p6.csv: no points", profiles={"p6.csv": "y,z\n"})
import_case("profile-csv-all-nan", "profiles/p6.csv: no points", profiles={"p6.csv": "y,z\nnan,nan\n,\n"})
import_case("profile-csv-empty", "profiles/p6.csv: empty file", profiles={"p6.csv": ""})
import_case("profile-csv-duplicate-axis", "profiles/p1.csv:1: header names axis y twice",
            profiles={"p1.csv": "y,y\n1,2\n"})
import_case("profile-csv-binary", "profiles/p1.csv:", profiles={"p1.csv": GARBAGE})
import_case("profile-csv-non-utf8", "profiles/p1.csv:3: not UTF-8", profiles={"p1.csv": b"y,z\n1,2\n3\xff,4\n"})
import_case("profile-csv-bom-crlf-ragged", "profiles/p1.csv:4: expected 2 values like line 1, got 3",
            profiles={"p1.csv": bom_crlf("y,z\n1,2\n3,4\n5,6,7\n")})
import_case("profile-csv-normals-differ", "the laser-plane normal (the constant column) is y",
            profiles={"p6.csv": "x,y,z\n1,0,2\n2,0,3\n"})
# Import flags.
import_case("import-radius-zero", "--radius:", radius="0")
import_case("import-radius-nan", "--radius:", radius="nan")
import_case("import-radius-text", "--radius", radius="big")
import_case("import-radius-metres", "--radius: 0.03475 mm is no calibration sphere", radius="0.03475")
import_case("import-convention-unknown", "--convention: 'abb_euler' is unknown", extra_args="--convention abb_euler")
import_case("import-convention-contradicts", "poses.dat: a KUKA data list holds kuka_xyzabc poses, not xyz_rotvec",
            extra_args="--convention xyz_rotvec")
import_case("import-units-bad", "--units: 'inch': expected mm or m", extra_args="--units inch")
import_case("import-pair-by-bad", "--pair-by: 'date': expected order or name", extra_args="--pair-by date")
import_case("import-side-bad", "--side: 'left': expected + or -", extra_args="--side left")
import_case("import-axes-bad", "--profile-axes: 'y,q' is not two different axes", extra_args="--profile-axes y,q")
import_case("import-poses-missing", "nothing.dat: not found", poses_arg="{input}/nothing.dat")
import_case("import-profiles-missing", "nothing: not found", profiles_arg="{input}/nothing")
import_case("import-out-is-input", "--out: ", out="{input}/profiles", extra_args="--force")
import_case("import-out-is-file", "--out: ", out="{input}/poses.dat", extra_args="--force")
import_case("import-poses-is-folder", "input/profiles: not found or not a regular file", poses_arg="{input}/profiles")

import_case("limit-import-points", "profiles/p1.csv:7: more than 5 points, the limit (raise it with --max-points)",
            extra_args="--max-points 5")
import_case("limit-import-samples", "poses.dat: 6 poses exceed the limit of 3 samples (raise it with --max-samples)",
            extra_args="--max-samples 3")
import_case("limit-import-nesting", "profiles/p1.yaml:6: nesting deeper than 2 levels, the limit (raise it with --max-nesting)", profile_format="yaml",
            extra_args="--max-nesting 2")
import_case("limit-import-file-mib", "poses.dat: 966 bytes exceeds the limit of 105 bytes (raise it with --max-file-mib)",
            extra_args="--max-file-mib 0.0001")
import_case("limit-import-profile-mib", "profiles/p1.csv: 626 bytes exceeds the limit of 105 bytes (raise it with --max-profile-mib)",
            extra_args="--max-profile-mib 0.0001")
import_case("flag-import-max-points-negative", "--max-points", extra_args="--max-points -1")


# The valid inputs the import cases break: each must import (tests/corpus/_valid/).
VALID = []
for pose_format in POSE_FORMATS:
    VALID.append((f"{pose_format}-csv", pose_format, "csv"))
VALID += [("kuka-yaml", "kuka", "yaml"), ("kuka-xml", "kuka", "xml")]


def write_files(root, files):
    for name, content in files.items():
        path = os.path.join(root, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(content if isinstance(content, bytes) else content.encode("utf-8"))


def write_case(c, root=ROOT):
    d = os.path.join(root, c["name"])
    os.makedirs(d)
    with open(os.path.join(d, "args"), "w") as f:
        f.write(c["args"] + "\n")
    with open(os.path.join(d, "expect"), "w") as f:
        f.write(c["expect"] + "\n")
    if c["files"] is not None:
        write_files(os.path.join(d, "input"), c["files"])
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
    names = [c["name"] for c in CASES]
    assert len(names) == len(set(names)), "duplicate case names"
    for c in CASES:
        write_case(c)
    valid = os.path.join(ROOT, "_valid")
    for name, pose_format, profile_format in VALID:
        write_case(dict(name=name, args=IMPORT_ARGS % POSE_FORMATS[pose_format][0], expect="",
                        files=import_files(pose_format, profile_format), session=None,
                        session_text=None), valid)
    # The session the session cases break (the test also grows it into the large cases).
    write_case(dict(name="session", args="check {session}", expect="", files=None,
                    session=base_session(), session_text=None, profiles={}, extra={}), valid)
    kinds = {}
    for c in CASES:
        kind = "import" if c["args"].startswith("import") else "session" if c["session"] is not None or c["session_text"] is not None else "flags"
        kinds[kind] = kinds.get(kind, 0) + 1
    print(f"{len(CASES)} cases in {os.path.relpath(ROOT)} ({kinds}), {len(VALID) + 1} valid inputs",
          file=sys.stderr)


if __name__ == "__main__":
    main()
