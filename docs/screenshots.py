#!/usr/bin/python3
"""Screenshots of the main window in four states, for the README: empty;
the live scan; two photoscans aligned with the histogram panel open; a
map with PCA candidates. Run by docs/screenshots.sh inside Xvfb and a
D-Bus session; drives the application through AT-SPI like the tests."""

import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from gui_driver import (Names, align, common_args, drive_and_photoscan,  # noqa: E402
                        find, log, menu, rawinput, start_app, start_server, stop, tree,
                        wait_for)



def shot(app, path):
    """The application's main window, cropped from the X screen."""
    rawinput.absoluteMotion(1270, 890)  # no tooltip in the picture
    time.sleep(1.5)  # let the canvas settle
    frame = wait_for("the main window", lambda: [f for f in app.children
                                                 if f.roleName == "frame"][0], 10)
    x, y = frame.position
    w, h = frame.size
    subprocess.run(["import", "-window", "root", "-crop", "%dx%d+%d+%d" % (w, h, x, y),
                    "+repage", "-strip", "-define", "png:compression-level=9", path],
                   check=True)
    log("wrote %s (%d x %d)" % (path, w, h))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common_args(ap)
    ap.add_argument("--tmp", required=True)
    args = ap.parse_args()
    names = Names("/nonexistent", "en")
    server = proc = None
    try:
        server, address = start_server(args.lasmapd, args.world, args.start, args.tmp)
        proc, app = start_app(args.app, address, "en")
        shot(app, os.path.join(args.out, "screenshot-empty.png"))

        menu(app, names, ("_Position", "_Subscribe"))
        menu(app, names, ("_Laser", "_Subscribe"))
        photoscan = find(app, names("_Photoscan"), "push button")
        wait_for("live scans", lambda: photoscan.sensitive, 30)
        shot(app, os.path.join(args.out, "screenshot-live.png"))

        photoscan.doActionNamed("click")
        time.sleep(0.5)
        drive_and_photoscan(app, names, 1.5, 0.5)
        align(app, names, {"Estimate in y": "0.5", "Angular estimate": "-15"})
        shot(app, os.path.join(args.out, "screenshot-align.png"))
        find(app, names("_Accept"), "push button").doActionNamed("click")
        # Two more legs, aligned from the odometry, to grow the map.
        for _ in range(2):
            drive_and_photoscan(app, names, 1.5)
            align(app, names, odometry=True)
            find(app, names("_Accept"), "push button").doActionNamed("click")

        menu(app, names, ("P_CA", "_Compute PCA…"))
        dialog = find(tree.root.application("lasmap"), names("Compute PCA"), "dialog")
        find(dialog, names("Grid step"), "spin button").text = "1"
        find(dialog, names("Heading step"), "spin button").text = "5"
        find(dialog, names("C_ompute"), "push button").doActionNamed("click")
        save = find(tree.root.application("lasmap"), names("Save the PCA"), "dialog", 120)
        find(save, names("_Don't save"), "push button").doActionNamed("click")
        menu(app, names, ("P_CA", "_Localize"))
        info = wait_for("the pose dialog", lambda: tree.root.application("lasmap").findChild(
            lambda n: n.roleName == "alert", retry=False, requireResult=False), 60)
        log("localized: %s" % " / ".join(c.name for c in info.findChildren(
            lambda n: n.roleName == "label")))
        info.findChildren(lambda n: n.roleName == "push button")[0].doActionNamed("click")
        find(app, "Zoom to fit", "push button").doActionNamed("click")
        shot(app, os.path.join(args.out, "screenshot-pca.png"))
        menu(app, names, ("_File", "_Quit"))
        time.sleep(1)
        # Quitting with the unsaved map asks first.
        for d in tree.root.application("lasmap").findChildren(lambda n: n.roleName == "alert"):
            d.findChildren(lambda n: n.roleName == "push button")[-1].doActionNamed("click")
    finally:
        stop(proc, server)


if __name__ == "__main__":
    main()
