#!/usr/bin/python3
"""The map-building workflow end to end, through AT-SPI as a user would.

Run by tests/gui-e2e.sh inside Xvfb and a D-Bus session: starts lasmapd
--sim at a known pose, then the real application connected to it, and
drives it with dogtail: Laser > Subscribe, Photoscan, the pad's Forward
and Spin left held down with the pointer, a second Photoscan, Align with
an estimate typed in the user's locale, Accept, File > Save Map... as the
original's Stage pair and as ROS PGM + YAML, (in English) Automatic mapping
while driving on and a .lmap saved, File > Quit. Then checks the
files: the Stage PGM is black with white walls, and the ROS map's
obstacles, placed in the world by the start pose, lie on the world's
walls. Widgets are found by their names in the run's language, read
from the compiled catalogue (so under es_ES they are the Spanish ones).
"""

import argparse
import math
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_driver import (Names, align, choose_file, common_args,  # noqa: E402
                        drive_and_photoscan, fail, find, hold, log, menu, start_app,
                        start_server, stop, tree, wait_for)


# ------------------------------------------------------------- the PGMs

def read_pgm(path):
    """(width, height, maxval, bytes) of a binary PGM (P5), comments allowed."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:2] != b"P5":
        fail("%s is not a binary PGM" % path)
    fields, i = [], 2
    while len(fields) < 3:
        while data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            while data[i:i + 1] not in (b"\n", b""):
                i += 1
            continue
        j = i
        while data[j:j + 1].isdigit():
            j += 1
        fields.append(int(data[i:j]))
        i = j
    w, h, maxval = fields
    pix = data[i + 1:]
    if len(pix) != w * h:
        fail("%s: %d pixels for %d x %d" % (path, len(pix), w, h))
    return w, h, maxval, pix


def read_yaml(path):
    """The few keys of a map_server YAML that the check needs."""
    out = {}
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if ":" not in line:
                continue
            k, v = line.split(":", 1)
            v = v.strip()
            if v.startswith("["):
                out[k.strip()] = [float(x) for x in v.strip("[]").split(",")]
            else:
                out[k.strip()] = v
    return out


class World:
    """The simulator's world: occupied cells of a ROS map, and distances."""

    def __init__(self, yaml_path):
        y = read_yaml(yaml_path)
        img = os.path.join(os.path.dirname(yaml_path), y["image"])
        self.res = float(y["resolution"])
        self.ox, self.oy = y["origin"][0], y["origin"][1]
        self.w, self.h, maxval, pix = read_pgm(img)
        thr = float(y.get("occupied_thresh", 0.65))
        # map_server: p = (maxval - v) / maxval, occupied above the threshold
        self.occ = set()
        for r in range(self.h):
            for c in range(self.w):
                if (maxval - pix[r * self.w + c]) / maxval > thr:
                    self.occ.add((c, self.h - 1 - r))

    def near_wall(self, x, y, tol):
        cx = int(math.floor((x - self.ox) / self.res))
        cy = int(math.floor((y - self.oy) / self.res))
        k = int(math.ceil(tol / self.res))
        for dy in range(-k, k + 1):
            for dx in range(-k, k + 1):
                if (cx + dx, cy + dy) in self.occ:
                    return True
        return False


def check_stage(pnm):
    w, h, maxval, pix = read_pgm(pnm)
    white = pix.count(255)
    black = pix.count(0)
    log("Stage PGM %s: %d x %d, %d white, %d black" % (pnm, w, h, white, black))
    if white + black != w * h:
        fail("the Stage PGM has pixels other than black and white")
    if white < 2000:
        fail("the Stage PGM shows too few wall pixels: %d" % white)
    if black < 10 * white:
        fail("the Stage PGM is not mostly black background")
    return white


def check_ros(yaml_path, world, start, quiet=False):
    y = read_yaml(yaml_path)
    img = os.path.join(os.path.dirname(yaml_path), y["image"])
    w, h, maxval, pix = read_pgm(img)
    res = float(y["resolution"])
    ox, oy = y["origin"][0], y["origin"][1]
    sx, sy, sth = start
    c, s = math.cos(sth), math.sin(sth)
    occupied = on_wall = 0
    for r in range(h):
        row = pix[r * w:(r + 1) * w]
        for col in range(w):
            if row[col] != 0:
                continue
            occupied += 1
            # pixel centre in the map frame (the first photoscan's), then
            # in the world by the start pose
            mx = ox + (col + 0.5) * res
            my = oy + (h - 1 - r + 0.5) * res
            wx, wy = sx + c * mx - s * my, sy + s * mx + c * my
            on_wall += world.near_wall(wx, wy, 0.1)
    share = on_wall / occupied if occupied else 0.0
    if quiet:
        return share
    log("ROS map %s: %d obstacle pixels, %.1f %% on the world's walls"
        % (img, occupied, 100 * share))
    if occupied < 200:
        fail("the ROS map shows too few obstacles: %d" % occupied)
    if share < 0.9:
        fail("only %.1f %% of the map's obstacles are on the world's walls" % (100 * share))
    return share


# -------------------------------------------------------------- the run

def two_photoscans(app, names, lang):
    """Laser > Subscribe, Photoscan, drive with the pad, Photoscan, Align
    with an estimate: returns the alignment's result text."""
    menu(app, names, ("_Position", "_Subscribe"))
    menu(app, names, ("_Laser", "_Subscribe"))
    photoscan = find(app, names("_Photoscan"), "push button")
    wait_for("Photoscan to be enabled (live scans arriving)", lambda: photoscan.sensitive, 30)
    log("live scans arriving")
    photoscan.doActionNamed("click")
    time.sleep(0.5)
    drive_and_photoscan(app, names, 1.2, 0.4)
    log("robot driven with the pad, second photoscan taken")
    # Forward about 0.4 m, turned left (anticlockwise: negative in the
    # original's terms), typed with the locale's decimal separator.
    sep = "," if lang == "es" else "."
    return align(app, names, {"Estimate in y": "0%s4" % sep, "Angular estimate": "-10"})


def save_map(app, names, target):
    made = target + ".pnm" if target.endswith(".eps") else target
    if os.path.exists(made):
        fail("%s is there before the save" % made)
    menu(app, names, ("_File", "_Save Map…"))
    choose_file(find(tree.root.application("lasmap"), names("Save map"), "dialog"), target)
    wait_for(made, lambda: os.path.exists(made), 30)
    log("saved %s" % made)


def lmap_scans(path):
    with open(path) as f:
        for line in f:
            if line.startswith("SCANS "):
                return int(line.split()[1])
    fail("%s has no SCANS line" % path)


def automatic_mapping(app, names, lmap):
    """Automatic mapping on, drive about 0.8 m (a new scan every 0.5 m):
    scans join the map by themselves (the .lmap saved after has more than
    the two accepted)."""
    find(app, names("A_utomatic mapping"), "check box").doActionNamed("click")
    hold(find(app, names("Forward"), "push button"), 3.0)
    time.sleep(1.5)
    save_map(app, names, lmap)
    n = lmap_scans(lmap)
    log("automatic mapping: the map has %d scans" % n)
    if n < 3:
        fail("automatic mapping added no scan to the 2 accepted")


def run(args):
    names = Names(args.localedir, args.lang)
    os.makedirs(args.out)  # a fresh one: the files must be this run's
    eps = os.path.join(args.out, "mapa.eps")
    ros = os.path.join(args.out, "mapa.yaml")
    if args.lang == "es":
        # The original's wording, not just any translation.
        for msgid, want in (("_File", "Archivo"), ("_Save Map…", "Guardar Mapa…"),
                            ("_Photoscan", "Fotografiar"), ("_Align", "Alinear"),
                            ("_Laser", "Láser")):
            if names(msgid) != want:
                fail("'%s' is '%s' in Spanish, not the original's '%s'"
                     % (msgid, names(msgid), want))
    start = [float(v) for v in args.start.split(",")]
    server = app_proc = None
    try:
        server, address = start_server(args.lasmapd, args.world, args.start, args.out)
        app_proc, app = start_app(args.app, address, args.lang)
        text = two_photoscans(app, names, args.lang)
        # x, y, angle, score, in the user's locale
        x, y, angle, score = [float(v.replace(",", "."))
                              for v in re.findall(r"-?\d+(?:[.,]\d+)?", text)[:4]]
        if y < 0.15:
            fail("the robot did not go forward between the photoscans: y = %.3f m" % y)
        if score < 50:
            fail("the alignment's score is only %.0f %%" % score)
        find(app, names("_Accept"), "push button").doActionNamed("click")
        save_map(app, names, eps)
        save_map(app, names, ros)
        if args.lang == "en":
            automatic_mapping(app, names, os.path.join(args.out, "auto.lmap"))
        menu(app, names, ("_File", "_Quit"))
        wait_for("the application to quit", lambda: app_proc.poll() is not None, 20)
        log("application quit (status %d)" % app_proc.returncode)
        if app_proc.returncode != 0:
            fail("the application exited with %d" % app_proc.returncode)
    finally:
        stop(app_proc, server)
    if not os.path.exists(eps):
        fail("no %s beside the PGM (the original's pair)" % eps)
    check_stage(eps + ".pnm")
    world = World(args.world)
    check_ros(ros, world, (start[0], start[1], math.radians(start[2])))
    # The check tells a misplaced map: 30 cm along x and y and 3° off,
    # far fewer pixels are within 10 cm of a wall.
    off = check_ros(ros, world, (start[0] + 0.3, start[1] + 0.3, math.radians(start[2] + 3)),
                    True)
    log("the same map 0.3 m, 0.3 m and 3° off: %.1f %% on the walls" % (100 * off))
    if off > 0.7:
        fail("the wall check does not tell a misplaced map (%.1f %%)" % (100 * off))
    log("PASS (%s)" % args.lang)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common_args(ap)
    ap.add_argument("--localedir", required=True)
    ap.add_argument("--lang", default="en")
    run(ap.parse_args())


if __name__ == "__main__":
    main()
