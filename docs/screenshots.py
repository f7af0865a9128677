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
from gui_driver import (Names, find, hold, log, menu, start_app,  # noqa: E402
                        start_server, stop, tree, wait_for)



def shot(app, path):
    """The application's main window, cropped from the X screen."""
    time.sleep(1.0)  # let the canvas settle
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
    ap.add_argument("--app", required=True)
    ap.add_argument("--lasmapd", required=True)
    ap.add_argument("--world", required=True)
    ap.add_argument("--start", default="12.5,9.5,0")
    ap.add_argument("--out", required=True)
    ap.add_argument("--tmp", required=True)
    args = ap.parse_args()
    names = Names("/nonexistent", "en")
    server = proc = None
    try:
        server, address = start_server(args.lasmapd, args.world, args.start, args.tmp)
        proc, app = start_app(args.app, address, "en")
        shot(app, os.path.join(args.out, "screenshot-empty.png"))

        menu(app, names, ("_Laser", "_Subscribe"))
        photoscan = find(app, names("_Photoscan"), "push button")
        wait_for("live scans", lambda: photoscan.sensitive, 30)
        shot(app, os.path.join(args.out, "screenshot-live.png"))

        photoscan.click()
        time.sleep(0.5)
        hold(find(app, names("Forward"), "push button"), 1.5)
        hold(find(app, names("Spin left"), "push button"), 0.5)
        time.sleep(1.0)
        wait_for("Photoscan enabled", lambda: photoscan.sensitive, 10)
        photoscan.click()
        find(app, names("_Align"), "push button").click()
        dialog = find(tree.root.application("lasmap"),
                      names("Enter the displacement estimates"), "dialog")
        find(dialog, names("Estimate in y"), "text").text = "0.5"
        find(dialog, names("Angular estimate"), "text").text = "-15"
        find(dialog, names("_Align"), "push button").click()
        result = find(app, names("Alignment result"), "label")
        wait_for("the result", lambda: "%" in result.name, 20)
        shot(app, os.path.join(args.out, "screenshot-align.png"))

        find(app, names("_Accept"), "push button").click()
        # Two more legs, aligned from the odometry, to grow the map.
        for _ in range(2):
            hold(find(app, names("Forward"), "push button"), 1.5)
            time.sleep(1.0)
            wait_for("Photoscan enabled", lambda: photoscan.sensitive, 10)
            photoscan.click()
            find(app, names("_Align"), "push button").click()
            dialog = find(tree.root.application("lasmap"),
                          names("Enter the displacement estimates"), "dialog")
            find(dialog, names("Use the _odometry"), "push button").click()
            find(dialog, names("_Align"), "push button").click()
            wait_for("the result", lambda: "%" in result.name, 20)
            find(app, names("_Accept"), "push button").click()

        menu(app, names, ("P_CA", "_Compute PCA…"))
        dialog = find(tree.root.application("lasmap"), names("Compute PCA"), "dialog")
        find(dialog, names("Grid step"), "spin button").text = "1"
        find(dialog, names("Heading step"), "spin button").text = "5"
        find(dialog, names("C_ompute"), "push button").click()
        save = find(tree.root.application("lasmap"), names("Save the PCA"), "dialog", 120)
        find(save, names("_Don't save"), "push button").click()
        menu(app, names, ("P_CA", "_Localize"))
        info = find(tree.root.application("lasmap"), names("The most likely pose of the laser"),
                    "alert", 60)
        log("localized: %s" % " / ".join(c.name for c in info.findChildren(
            lambda n: n.roleName == "label")))
        info.findChildren(lambda n: n.roleName == "push button")[0].click()
        find(app, "Zoom to fit", "push button").click()
        shot(app, os.path.join(args.out, "screenshot-pca.png"))
        menu(app, names, ("_File", "_Quit"))
        time.sleep(1)
        # Quitting with the unsaved map asks first.
        for d in tree.root.application("lasmap").findChildren(lambda n: n.roleName == "alert"):
            d.findChildren(lambda n: n.roleName == "push button")[-1].click()
    finally:
        stop(proc, server)


if __name__ == "__main__":
    main()
