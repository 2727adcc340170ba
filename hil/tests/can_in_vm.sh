#!/bin/sh
# Run inside the test VM (tests/vcan/run_in_vm.sh) by ctest exo_hil_vcan_vm: the SocketCAN
# back-end and the CANopen master against exo_drive_emu over the kernel's vcan0. Every test must
# run: a skip here (no vcan0, no emulator) is a failure.
export EXO_DRIVE_EMU=/opt/test/exo_drive_emu
/opt/test/exo_hil_vcan_tests --gtest_color=no > /tmp/vcan.out 2>&1
rc=$?
cat /tmp/vcan.out
if grep -q "SKIPPED" /tmp/vcan.out; then
  echo "FAIL: tests were skipped in the VM"
  exit 1
fi
exit $rc
