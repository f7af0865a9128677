"""The application shell under Xvfb against a real lasmapd --sim, driven
through AT-SPI (dogtail): connection, subscriptions, the arrow keys and
the pad driving the robot (its odometry read by lasmap-client), release
stopping it, the pointer position and the wheel zoom, the Stage/Real
radio, a lost server shown and reconnected. Run by tests/gui-shell.sh."""

import argparse
import os
import re
import subprocess
import sys
import time

from dogtail.config import config

config.checkForA11y = False
config.searchCutoffCount = 40
config.searchBackoffDuration = 0.25
config.defaultDelay = 0.2
config.logDebugToFile = False
config.logDebugToStdOut = False

from dogtail import rawinput, tree  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--app", required=True)
ap.add_argument("--lasmapd", required=True)
ap.add_argument("--client", required=True)
ap.add_argument("--world", required=True)
ap.add_argument("--tmp", required=True)
args = ap.parse_args()
T0 = time.monotonic()
procs = []


def log(msg):
    print("[%5.1f s] %s" % (time.monotonic() - T0, msg), flush=True)


def fail(msg):
    print("FAIL: " + msg, flush=True)
    subprocess.run(["import", "-window", "root", os.path.join(args.tmp, "fail.png")])
    for p in procs:
        p.kill()
    sys.exit(1)


def wait_for(what, fn, timeout=20.0):
    end = time.monotonic() + timeout
    while True:
        try:
            v = fn()
        except Exception:
            v = None
        if v:
            return v
        if time.monotonic() > end:
            fail("timed out waiting for " + what)
        time.sleep(0.2)


def start_server(port):
    pf = os.path.join(args.tmp, "port")
    if os.path.exists(pf):
        os.unlink(pf)
    # Exact odometry: the test judges the commands the pad sends, not
    # the simulated wheels' noise.
    p = subprocess.Popen([args.lasmapd, "--sim", args.world, "--listen",
                          "127.0.0.1:%d" % port, "--port-file", pf,
                          "--odometry-noise", "0", "--odometry-slip", "0"],
                         stderr=open(os.path.join(args.tmp, "lasmapd.log"), "a"))
    procs.append(p)
    port = int(wait_for("lasmapd's port file",
                        lambda: open(pf).read().strip() or None))
    return p, port


def odometry(port):
    out = subprocess.run([args.client, "--server", "127.0.0.1:%d" % port, "state"],
                         capture_output=True, text=True, timeout=10).stdout.split()
    return float(out[0]), float(out[1]), float(out[2])


server, port = start_server(0)
log("lasmapd on port %d" % port)
env = dict(os.environ)
app_proc = subprocess.Popen([args.app, "--server", "127.0.0.1:%d" % port], env=env,
                            stderr=open(os.path.join(args.tmp, "lasmap.log"), "w"))
procs.append(app_proc)
app = wait_for("lasmap on the accessibility bus",
               lambda: tree.root.application("lasmap"), 30)


def label_with(text):
    return app.findChild(lambda n: n.roleName == "label" and text in (n.name or ""),
                         retry=False, requireResult=False)


wait_for("'Connected to 127.0.0.1:%d (simulated robot)'" % port,
         lambda: label_with("Connected to 127.0.0.1:%d (simulated robot)" % port))
log("connected")

pad_fwd = app.child(name="Forward", roleName="push button")
if pad_fwd.sensitive:
    fail("the pad is sensitive before Position > Subscribe")


def menu(top, item):
    m = app.child(name=top, roleName="menu")
    m.click()
    m.child(name=item).click()
    time.sleep(0.3)


menu("Laser", "Subscribe")
menu("Position", "Subscribe")
wait_for("the pad to become sensitive", lambda: pad_fwd.sensitive)
log("laser and position subscribed, pad sensitive")

# The arrow key held drives forward; released, the robot stops. Each
# step waits for its effect (with a deadline) rather than sleeping a
# fixed time, so that a loaded machine is slower but not wrong.
def dist(p, q):
    return ((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2) ** 0.5


def settled():
    a = odometry(port)
    time.sleep(0.5)
    b = odometry(port)
    return b if dist(a, b) <= 0.005 and abs(b[2] - a[2]) < 0.5 else None


x0 = wait_for("the robot to stand still", settled)
rawinput.holdKey("Up")
moving = wait_for("holding Up to drive the robot 0.1 m",
                  lambda: (lambda p: p if dist(p, x0) >= 0.1 else None)(odometry(port)))
rawinput.releaseKey("Up")
t_release = time.monotonic()
still = wait_for("the robot to stop when Up was released", settled, 10)
log("Up held: moved %.3f m, turned %.1f deg; stopped %.1f s after release" %
    (dist(moving, x0), moving[2] - x0[2], time.monotonic() - t_release))
if abs(moving[2] - x0[2]) > 5:
    fail("Up turned the robot (%.1f deg)" % (moving[2] - x0[2]))
if dist(still, x0) > 3.0:
    fail("the robot went on after Up was released (%.2f m)" % dist(still, x0))


# The pad's Spin left held turns the robot anticlockwise, in Real mode
# (pad commands) too.
def turned_from(a0):
    turn = (odometry(port)[2] - a0 + 540) % 360 - 180
    if turn <= -5:
        fail("Spin left turned the robot clockwise (%.1f deg)" % turn)
    return turn if turn >= 5 else None


menu("Position", "Real robot")
spin = app.child(name="Spin left", roleName="push button")
a0 = wait_for("the robot to stand still", settled)[2]
(sx, sy), (sw, sh) = spin.position, spin.size
rawinput.press(sx + sw // 2, sy + sh // 2)
turn = wait_for("Spin left to turn the robot anticlockwise 5 deg", lambda: turned_from(a0))
rawinput.release(sx + sw // 2, sy + sh // 2)
wait_for("the robot to stop when Spin left was released", settled, 10)
log("Spin left held (Real robot: pad commands): turned %.1f deg" % turn)
menu("Position", "Stage simulator")

# The pointer's position in metres, and the wheel zoom.
zoom = app.child(roleName="spin button")
z0 = float(zoom.text.replace(",", "."))
scroller = app.findChild(lambda n: n.roleName == "scroll pane", retry=False)
(cx, cy), (cw, ch) = scroller.position, scroller.size
rawinput.absoluteMotion(cx + cw // 2, cy + ch // 2)
time.sleep(0.5)
rawinput.absoluteMotion(cx + cw // 2 + 100, cy + ch // 2 - 50)
pos = wait_for("the pointer position in the status bar",
               lambda: label_with(" m, y "))
log("status bar: %s" % pos.name)
if not re.match(r"^x -?[0-9]+\.[0-9]{2} m, y -?[0-9]+\.[0-9]{2} m$", pos.name):
    fail("pointer position label: %r" % pos.name)
rawinput.click(cx + cw // 2, cy + ch // 2, button=4)
z1 = wait_for("the wheel to zoom in",
              lambda: float(zoom.text.replace(",", ".")) > z0 * 1.1 and
              float(zoom.text.replace(",", ".")))
log("wheel up: zoom %.0f %% -> %.0f %%" % (z0, z1))

# A lost server is shown and the client reconnects when it is back.
server.terminate()
server.wait()
wait_for("the lost server in the status bar", lambda: label_with("lost"))
log("server lost: %s" % label_with("lost").name)
server, _ = start_server(port)
wait_for("the reconnection", lambda: label_with("Connected to 127.0.0.1:%d" % port), 30)
log("reconnected")

subprocess.run(["import", "-window", "root", os.path.join(args.tmp, "shell.png")])
app_proc.terminate()
rc = app_proc.wait(timeout=10)
server.terminate()
server.wait()
log("lasmap exited with status %d on SIGTERM" % rc)
if rc != 0:
    fail("lasmap exited with status %d" % rc)
print("gui-shell: all checks passed")
