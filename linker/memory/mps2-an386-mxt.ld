/* The production MXT controller image on QEMU mps2-an386 (boards/apps/controller_mps2_mxt.cpp):
 * the board's memory map (SSRAM1 at 0 holds the image, SSRAM2/3 at 0x20000000 the data) cut to
 * the image's budget, so that an image outgrowing it does not link (docs/mxt.md, "Production
 * image"). The issue's goal is 64 KiB of flash and 16 KiB of RAM with the stack; the image with
 * wire v2 is 73.4 KB / 16.4 KB with the stack (2026-12-25; docs/mxt.md), so the
 * budget here is the goal not yet reached: 96 KiB and 24 KiB.
 * The stack: the deepest use measured on this image, 3 048 B (stack_high_water_bytes of six
 * HIL runs hil_m4f_mxt_production{,_xyz}, 2 920 - 3 048 B, 2026-12-25), plus the same 900 B.
 * It grew from 2 896 B when the image stopped linking the core's -O2 instantiation of the
 * Cartesian motion generator (motion_float.cpp.obj, pulled in by the profiles' extern
 * templates): the image's own -Os one is inlined into the servo's step, whose frame is on the
 * deepest path (static RAM -104 B with it, so the RAM with the stack does not grow).
 * Before: the deepest use measured on this image, 2 896 B (stack_high_water_bytes of six
 * HIL runs hil_m4f_mxt_production{,_xyz}, 2 788 - 2 896 B, 2026-12-24), plus the same 900 B as
 * before. The deepest path is the run loop's: run 840 B + the servo's step 696 B + the solve
 * 1 016 B with its callees 112 B + main 80 B = 2 744 B by -fcallgraph-info at the LTO link (the
 * rest measured: an exception entry, the handlers). The servo's step, its slowed branch and the
 * inverse's solve have frames of their own (LIEACT_OWN_FRAME: before, the run loop's frame was
 * 1 936 B with all of them inlined), the solve no longer keeps a regularised copy of its Gram
 * matrix (1 176 -> 1 016 B), the robot model's chain is built in place (the construction's
 * make_model 1 288 -> 696 B; the construction path is now 2 612 B). 3 000 - 3 036 B measured
 * with only the step and the solve out of line.
 * Before that round: 3 932 B (stack_high_water_bytes of ten
 * HIL runs hil_m4f_mxt_production{,_xyz}, wire v2, 2026-12-24, after the session's one keyed
 * MAC state of 144 B and the inbox item of 160 B: nine read 3 836 B, one 3 932 B, 96 B more,
 * about an exception entry landing on the deepest path; 3 964 B before, in four runs; the run
 * loop is the deepest path, where an item and a MAC state are copied), plus 900 B (23 %) for
 * what the runs did not reach: an exception
 * entry on the deepest call (26 words with the FPU context), the LAN9118 / UART / SysTick
 * handlers' frames (under 200 B), the fault report's path (under 512 B). Deepest frames
 * (-fstack-usage at the LTO link, after the session and inbox round): the run loop 1 936 B
 * (2 040 B before) + the MXT receive path 888 B; the construction 1 328 B + the robot model's
 * 1 288 B; boot 1 616 B (before 2026-12-24: the construction 2 144 B, with a robot
 * model and a servo configuration temporary, and 4 228 B measured; docs/mxt.md). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 96K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 24K
}
LIEACT_STACK_SIZE = 3948;  /* 3 048 B measured + 900 B */
LIEACT_MEMORY_DEFINED = 1;
