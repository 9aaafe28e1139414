#!/usr/bin/env bash
# Boots Debian 12's own 6.1 kernel in QEMU (TCG, no KVM needed) with can, can-raw and vcan loaded,
# and runs kernel_oracle there against vcan0: the real CAN_RAW filters, error mask, FD switch and
# SO_TIMESTAMP against our pure functions (shared/reference/io.md §1d). About 10-30 s.
#   run_kernel_oracle.sh <kernel_oracle binary> <work dir holding linux-image-6.1.0-58-amd64_*.deb>
# Exit 77 (ctest: skipped) with a message when qemu, busybox or the kernel package is missing.
set -euo pipefail
oracle=$1
work=$2
kver=6.1.0-58-amd64

skip() { echo "skipped: $*"; exit 77; }
command -v qemu-system-x86_64 >/dev/null ||
  skip "qemu-system-x86_64 is missing (apt-get install --no-install-recommends qemu-system-x86)"
[ -x /bin/busybox ] || skip "/bin/busybox is missing (apt-get install busybox-static)"
deb=$(ls "$work"/linux-image-${kver}_*_amd64.deb 2>/dev/null | head -n 1 || true)
[ -n "$deb" ] ||
  skip "no kernel package in $work; fetch it (68 MB) with: mkdir -p $work && cd $work && apt-get download linux-image-$kver"

kernel=$work/kernel
if [ ! -f "$kernel/boot/vmlinuz-$kver" ]; then
  rm -rf "$kernel"
  dpkg -x "$deb" "$kernel"
fi
modules=$kernel/lib/modules/$kver/kernel

root=$work/initramfs
rm -rf "$root"
mkdir -p "$root"/{bin,dev,proc,sys,lib,lib64,modules}
cp /bin/busybox "$root/bin/"
for applet in sh mount insmod ip poweroff echo; do ln -s busybox "$root/bin/$applet"; done
cp "$modules/net/can/can.ko" "$modules/drivers/net/can/dev/can-dev.ko" \
   "$modules/net/can/can-raw.ko" "$modules/drivers/net/can/vcan.ko" "$root/modules/"
cp "$oracle" "$root/bin/kernel_oracle"
# The oracle's shared libraries (libseamtrack, fmt, the C++ runtime, ...) and the loader.
ldd "$oracle" | grep -o '/[^ ]*' | while read -r lib; do
  case "$lib" in
    */ld-linux*) cp -L "$lib" "$root/lib64/" ;;
    *) cp -L "$lib" "$root/lib/" ;;
  esac
done
cat > "$root/init" <<'INIT'
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in can can-dev can-raw vcan; do insmod /modules/$m.ko; done
ip link add dev vcan0 type vcan
ip link set vcan0 mtu 72
ip link set vcan0 up
LD_LIBRARY_PATH=/lib /bin/kernel_oracle vcan0
echo "kernel oracle exit code $?"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | /bin/busybox cpio -o -H newc 2>/dev/null) | gzip -1 > "$work/initrd.gz"

console=$work/console.log
timeout 240 qemu-system-x86_64 -m 512 -nographic -no-reboot -monitor none \
  -kernel "$kernel/boot/vmlinuz-$kver" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 quiet panic=-1" </dev/null >"$console" 2>&1 || true
tr -d "\r" < "$console" | grep -aoE "(ok   |FAIL |  kernel:|  passes\(\):|kernel oracle).*" || true
grep -q "kernel oracle: all .* cases passed" "$console" || {
  echo "the kernel oracle did not pass; the guest's console is in $console"
  exit 1
}
