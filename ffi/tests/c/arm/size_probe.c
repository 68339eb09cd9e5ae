/* Flash and RAM that soleguard adds to a firmware: this program is linked twice, with
 * -DWITH_SOLEGUARD (one monitor: init, update per sample, drain events, read status) and without
 * (the same sample loop, no soleguard calls); run.sh prints the difference of the two images.
 * Run under QEMU, the WITH_SOLEGUARD build also prints the stack the soleguard calls used
 * (painted below main's frame, scanned afterwards). */
#include <stdint.h>
#include <stdio.h>

#include "soleguard.h"

volatile float sensor[6];
volatile uint32_t sink;

#ifdef WITH_SOLEGUARD
static SoleguardMonitorStorage storage;
#endif

#define PAINT_WORDS 2048u /* 8 KiB below main's frame */
#define PAINT 0x5a17c0deu

#ifdef WITH_SOLEGUARD
/* Paints [bottom, sp - 64 B): the 64 B next to main's frame stay for the calls made here. */
static inline __attribute__((always_inline)) void paint(volatile uint32_t *bottom, uint32_t *sp) {
  for (volatile uint32_t *p = bottom; p < sp - 16; p++) *p = PAINT;
}
/* Bytes below main's frame that something wrote since the last paint. */
static inline __attribute__((always_inline)) unsigned used(volatile uint32_t *bottom, uint32_t *sp) {
  volatile uint32_t *p = bottom;
  while (p < sp && *p == PAINT) p++;
  return (unsigned)((uintptr_t)sp - (uintptr_t)p);
}
#endif

int main(void) {
#ifdef WITH_SOLEGUARD
  uint32_t *sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  volatile uint32_t *bottom = sp - PAINT_WORDS;
  unsigned init_stack;
  paint(bottom, sp);
  SoleguardConfig c;
  SoleguardMonitor *m = 0;
  soleguard_config_default(&c);
  c.sole_shape = SOLEGUARD_SOLE_SHAPE_CIRCLE;
  c.sole_size[0] = 0.12f;
  c.mu = 0.6f;
  if (soleguard_monitor_init(&storage, sizeof storage, &c, &m, 0) != SOLEGUARD_RESULT_OK) return 1;
  init_stack = used(bottom, sp);
  paint(bottom, sp);
#endif
  for (uint32_t t = 1; t <= 1000; t++) {
    float f[3] = {sensor[0], sensor[1], sensor[2]}, mo[3] = {sensor[3], sensor[4], sensor[5]};
#ifdef WITH_SOLEGUARD
    SoleguardSample s = {t * 1000u, {f[0], f[1], f[2]}, {mo[0], mo[1], mo[2]}, 0};
    SoleguardStatus st;
    SoleguardEvent e;
    soleguard_monitor_update(m, &s, &st);
    while (soleguard_monitor_pop_event(m, &e) == SOLEGUARD_RESULT_OK) sink += e.to.kind;
    soleguard_monitor_status(m, &st);
    sink += st.state.kind;
#else
    sink += (uint32_t)(f[0] + f[1] + f[2] + mo[0] + mo[1] + mo[2]) + t;
#endif
  }
#ifdef WITH_SOLEGUARD
  printf("size probe: stack below main's frame: init %u bytes, update/pop_event/status %u bytes\n",
         init_stack, used(bottom, sp));
#else
  printf("size probe: %u\n", (unsigned)sink); /* the same stdio in both images */
#endif
  return 0;
}
