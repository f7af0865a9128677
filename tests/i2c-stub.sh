#!/bin/sh
# The Linux i2c-dev backend on a real kernel I2C adapter: the i2c-stub
# module with a register file at 0x58. Uses a stub that is already loaded,
# or loads i2c-dev and i2c-stub (and unloads what it loaded). Where that
# cannot be done the test is skipped (exit 77) and says exactly why.
set -u
prog=${top_builddir:?}/tests/check_i2c_stub
loaded=""
tmp=""
cleanup() {
	[ -n "$tmp" ] && rm -rf "$tmp"
	[ -n "$loaded" ] && modprobe -r i2c-stub 2>/dev/null
}
trap cleanup EXIT
skip() {
	echo "linux-bus: skipped: $*"
	exit 77
}

# The adapter named "SMBus stub driver", as i2c-N.
find_stub() {
	for a in /sys/class/i2c-adapter/i2c-*; do
		[ -r "$a/name" ] || continue
		[ "$(cat "$a/name")" = "SMBus stub driver" ] && { basename "$a"; return 0; }
	done
	return 1
}

if ! adapter=$(find_stub); then
	command -v modprobe >/dev/null 2>&1 ||
		skip "cannot load i2c-stub: modprobe not found (install kmod)"
	[ "$(id -u)" = 0 ] ||
		skip "cannot load i2c-stub: loading kernel modules needs root (or run 'modprobe i2c-dev && modprobe i2c-stub chip_addr=0x58' as root first)"
	out=$(modprobe i2c-dev 2>&1) || skip "cannot load i2c-dev: $out"
	out=$(modprobe i2c-stub chip_addr=0x58 2>&1) || skip "cannot load i2c-stub: $out"
	loaded=yes
	adapter=$(find_stub) ||
		skip "i2c-stub loaded, but no adapter named 'SMBus stub driver' appeared"
fi
if [ -r /sys/module/i2c_stub/parameters/chip_addr ] &&
	! tr ',' '\n' < /sys/module/i2c_stub/parameters/chip_addr | grep -qx '88'; then
	skip "i2c-stub is loaded without a chip at 0x58 (chip_addr=$(cat /sys/module/i2c_stub/parameters/chip_addr)); reload it with chip_addr=0x58"
fi

dev=/dev/$adapter
if [ ! -c "$dev" ]; then
	# No udev here: make the node from the i2c-dev class entry.
	[ -r "/sys/class/i2c-dev/$adapter/dev" ] ||
		skip "$adapter exists but i2c-dev gives it no device node (is i2c-dev loaded?)"
	tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-i2c-XXXXXX") || exit 99
	majmin=$(cat "/sys/class/i2c-dev/$adapter/dev")
	mknod "$tmp/$adapter" c "${majmin%%:*}" "${majmin#*:}" ||
		skip "cannot create a device node for $adapter"
	dev=$tmp/$adapter
fi
[ -r "$dev" ] && [ -w "$dev" ] || skip "$dev is not readable and writable by $(id -un) (group i2c?)"

LASMAP_I2C_STUB_DEV=$dev "$prog"
