"""Helpers for driving the LasMap application through AT-SPI (dogtail):
used by tests/gui-e2e.py and docs/screenshots.py. Import it before
anything else from dogtail: it configures dogtail first."""

import gettext
import os
import signal
import subprocess
import sys
import time

from dogtail.config import config

config.checkForA11y = False      # the session bus is ours; GTK has its bridge
config.searchCutoffCount = 40    # tries before a widget is declared missing
config.searchBackoffDuration = 0.25
config.defaultDelay = 0.2
config.actionDelay = 0.2
config.typingDelay = 0.02
config.logDebugToFile = False
config.logDebugToStdOut = False

from dogtail import predicate, rawinput, tree  # noqa: E402

T0 = time.monotonic()


def log(msg):
    print("[%5.1f s] %s" % (time.monotonic() - T0, msg), flush=True)


FAIL_SHOT = os.environ.get("LASMAP_GUI_FAIL_SHOT")


def fail(msg):
    print("FAIL: " + msg, flush=True)
    if FAIL_SHOT:
        # What the screen showed, to see why.
        subprocess.run(["import", "-window", "root", FAIL_SHOT], check=False)
        print("screen saved as " + FAIL_SHOT, flush=True)
    raise SystemExit(1)


def wait_for(what, fn, timeout=30.0, step=0.2):
    """Poll fn() until it returns something true; fail after timeout."""
    end = time.monotonic() + timeout
    while True:
        try:
            v = fn()
        except Exception:  # the tree changes under us: try again
            v = None
        if v:
            return v
        if time.monotonic() > end:
            fail("timed out after %.0f s waiting for %s" % (timeout, what))
        time.sleep(step)


class Names:
    """Widget names in the run's language, from the compiled catalogue."""

    def __init__(self, localedir, lang):
        self.t = gettext.translation("lasmap", localedir, languages=[lang], fallback=True)

    def __call__(self, msgid):
        return self.t.gettext(msgid).replace("_", "")


# Roles that count as one: a file chooser and an alert are dialogs too.
ROLES = {"dialog": ("dialog", "file chooser", "alert")}


def find(node, name, role, timeout=20.0):
    roles = ROLES.get(role, (role,))
    return wait_for("%s '%s'" % (role, name),
                    lambda: node.findChild(lambda n: n.name == name and n.roleName in roles,
                                           retry=False, requireResult=False),
                    timeout)


MENU_ITEMS = ("menu item", "check menu item", "radio menu item")


def menu(app, names, path):
    """Click through a menu path, e.g. ('_File', '_Save Map…'): each item is
    looked for inside the menu before it (Subscribe is in two menus)."""
    node = find(app, names(path[0]), "menu")
    node.doActionNamed("click")
    for item in path[1:]:
        name = names(item)
        parent = node
        node = wait_for("menu item '%s'" % name, lambda: parent.findChild(
            lambda n: n.name == name and n.roleName in MENU_ITEMS,
            retry=False, requireResult=False), 15)
        wait_for("'%s' enabled" % name, lambda n=node: n.sensitive, 15)
        # The item's own action: no pointer needed, whether or not the
        # menu has been drawn yet.
        node.doActionNamed("click")


def hold(node, seconds):
    """Press the pointer on a widget and keep it down: the pad drives while
    a button is held, as a user's does."""
    x, y = node.position
    w, h = node.size
    cx, cy = x + w // 2, y + h // 2
    rawinput.absoluteMotion(cx, cy)
    rawinput.press(cx, cy, 1)
    time.sleep(seconds)
    rawinput.release(cx, cy, 1)



def start_server(lasmapd, world, start, out):
    """lasmapd --sim at @start ("x,y,deg") on a free loopback port:
    (process, "127.0.0.1:PORT")."""
    port_file = os.path.join(out, "port")
    if os.path.exists(port_file):
        os.unlink(port_file)
    server = subprocess.Popen([lasmapd, "--sim", world, "--start", start,
                               "--listen", "127.0.0.1:0", "--port-file", port_file],
                              stdout=subprocess.DEVNULL, stderr=sys.stderr)
    port = wait_for("lasmapd's port file",
                    lambda: os.path.exists(port_file) and open(port_file).read().strip(), 20)
    log("lasmapd --sim at 127.0.0.1:%s, start %s" % (port, start))
    return server, "127.0.0.1:" + port


def start_app(app, server, lang, extra=()):
    """The application connected to @server: (process, its accessible node)."""
    env = dict(os.environ)
    env["LANGUAGE"] = lang
    proc = subprocess.Popen([app, "--server", server] + list(extra), env=env)
    node = wait_for("the application on the accessibility bus",
                    lambda: tree.root.application("lasmap"), 40)
    log("application up")
    return proc, node


def stop(*procs):
    for p in procs:
        if p and p.poll() is None:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()


def choose_file(dialog, path):
    """Give a file chooser @path as a user does: in its name entry (Ctrl+L
    first when it has none showing), then Enter. GTK's chooser only takes
    a path from real key presses, and the keyboard goes where the pointer
    is (there is no window manager)."""
    def entries():
        return [n for n in dialog.findChildren(lambda n: n.roleName == "text") if n.showing]

    x, y = dialog.position
    rawinput.absoluteMotion(x + 40, y + 40)
    if not entries():
        rawinput.keyCombo("<Control>l")
    entry = wait_for("the file name entry", lambda: entries()[0], 10)
    entry.text = path
    ex, ey = entry.position
    rawinput.absoluteMotion(ex + 5, ey + 5)
    entry.grabFocus()
    time.sleep(0.3)
    rawinput.pressKey("End")
    rawinput.typeText(" ")
    rawinput.pressKey("BackSpace")
    time.sleep(0.3)
    rawinput.pressKey("Return")
    # Out of the way of the menus the next step opens.
    rawinput.absoluteMotion(1200, 850)


def common_args(ap):
    """The options both scripts take."""
    ap.add_argument("--app", required=True)
    ap.add_argument("--lasmapd", required=True)
    ap.add_argument("--world", required=True)
    ap.add_argument("--start", default="12.5,9.5,0")
    ap.add_argument("--out", required=True)


def drive_and_photoscan(app, names, forward_s, spin_s=0.0):
    """Hold the pad's Forward (then Spin left) down, wait for the robot to
    stop, take a photoscan."""
    hold(find(app, names("Forward"), "push button"), forward_s)
    if spin_s:
        hold(find(app, names("Spin left"), "push button"), spin_s)
    time.sleep(1.0)  # the robot stops; a fresh scan arrives
    photoscan = find(app, names("_Photoscan"), "push button")
    wait_for("Photoscan enabled", lambda: photoscan.sensitive, 10)
    photoscan.doActionNamed("click")


def align(app, names, fields=None, odometry=False):
    """Align: the estimate dialog filled with @fields ({accessible name:
    text}) or the odometry, then the panel's result text."""
    button = find(app, names("_Align"), "push button")
    wait_for("Align enabled (two photoscans)", lambda: button.sensitive, 10)
    button.doActionNamed("click")
    dialog = find(tree.root.application("lasmap"),
                  names("Enter the displacement estimates"), "dialog")
    for name, text in (fields or {}).items():
        find(dialog, names(name), "text").text = text
    if odometry:
        find(dialog, names("Use the _odometry"), "push button").doActionNamed("click")
    find(dialog, names("_Align"), "push button").doActionNamed("click")
    result = find(app, names("Alignment result"), "label")
    # The label's name is fixed; its text is the result.
    text = wait_for("the alignment's result", lambda: result.text if "%" in result.text else None,
                    20)
    log("aligned: %s" % text.replace("\n", " / "))
    return text
