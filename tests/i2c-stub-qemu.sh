#!/bin/sh
# Run tests/i2c-stub.sh on a kernel that has i2c-stub, for machines whose
# own kernel has none (containers, micro-VMs): Debian's kernel boots under
# qemu with an initramfs holding busybox, kmod, the i2c modules and the
# test. Two passes: the stub as it is (I2C-block transfers), then with
# byte-data transfers only (the backend's fallback path).
#
# Not part of `make check` (it downloads a kernel package and boots it
# under emulation). Needs qemu-system-x86, busybox-static and kmod:
#   tests/i2c-stub-qemu.sh [BUILD_DIR]        (default: _build)
# KERNEL_DEB=path.deb uses a kernel package already at hand.
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$src/_build}" && pwd)
for tool in qemu-system-x86_64 busybox depmod; do
	command -v "$tool" >/dev/null 2>&1 || {
		echo "i2c-stub-qemu: $tool not found (apt-get install qemu-system-x86 busybox-static kmod)" >&2
		exit 2
	}
done
[ -x "$build/tests/check_i2c_stub" ] || {
	echo "i2c-stub-qemu: $build/tests/check_i2c_stub not built (make check first)" >&2
	exit 2
}
work=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-qemu-XXXXXX")
trap 'rm -rf "$work"' EXIT

deb=${KERNEL_DEB:-}
if [ -z "$deb" ]; then
	pkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-/ {print $2; exit}')
	(cd "$work" && apt-get download -q "$pkg" >/dev/null)
	deb=$(ls "$work"/linux-image-*.deb)
fi
dpkg-deb -x "$deb" "$work/k"
K=$(ls "$work/k/lib/modules")

root=$work/root
mkdir -p "$root/bin" "$root/sbin" "$root/proc" "$root/sys" "$root/dev" "$root/tmp" \
	"$root/lib/modules/$K/kernel/drivers" "$root/lasmap/tests"
cp "$(command -v busybox)" "$root/bin/busybox"
for a in $("$root/bin/busybox" --list); do
	[ -e "$root/bin/$a" ] || ln -s busybox "$root/bin/$a"
done
rm -f "$root/bin/modprobe"
cp "$(command -v kmod)" "$root/sbin/kmod"
ln -s kmod "$root/sbin/modprobe"
cp "$work/k/lib/modules/$K"/modules.builtin* "$work/k/lib/modules/$K/modules.order" \
	"$root/lib/modules/$K/"
cp -a "$work/k/lib/modules/$K/kernel/drivers/i2c" "$root/lib/modules/$K/kernel/drivers/"
depmod -b "$root" "$K"
cp "$build/tests/check_i2c_stub" "$root/lasmap/tests/"
cp "$src/tests/i2c-stub.sh" "$root/lasmap/tests/"
for bin in "$root/sbin/kmod" "$root/lasmap/tests/check_i2c_stub"; do
	ldd "$bin" | awk '/=> \// {print $3} /^\t\/lib/ {print $1}' | while read -r lib; do
		mkdir -p "$root$(dirname "$lib")"
		cp -L "$lib" "$root$lib"
	done
done
cat > "$root/init" <<'EOF'
#!/bin/sh
export PATH=/sbin:/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
echo "== kernel $(uname -r), pass 1: i2c-stub as loaded by the test"
top_builddir=/lasmap sh /lasmap/tests/i2c-stub.sh
echo "== pass 1 status $?"
echo "== pass 2: i2c-stub with SMBus byte-data transfers only"
modprobe i2c-dev
modprobe i2c-stub chip_addr=0x58 functionality=0x00180000
top_builddir=/lasmap sh /lasmap/tests/i2c-stub.sh
echo "== pass 2 status $?"
poweroff -f
EOF
chmod +x "$root/init"
(cd "$root" && find . | busybox cpio -o -H newc 2>/dev/null | gzip -1) > "$work/initrd.gz"
timeout 900 qemu-system-x86_64 -m 512 -nographic -no-reboot \
	-kernel "$work/k/boot/vmlinuz-$K" -initrd "$work/initrd.gz" \
	-append "console=ttyS0 quiet panic=-1" > "$work/console.log" 2>&1 || true
# The console starts with the firmware's screen codes: print from our
# first line on.
tr -d '\r' < "$work/console.log" | sed -n '/== kernel/,/^== pass 2 status/p' |
	sed 's/^.*\(== kernel\)/\1/'
grep -q '^== pass 1 status 0' "$work/console.log" && grep -q '^== pass 2 status 0' "$work/console.log"
