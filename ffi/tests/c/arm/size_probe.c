/* Flash and RAM that soleguard adds to a firmware: this program is linked twice, with
 * -DWITH_SOLEGUARD (one monitor: init, update per sample, drain events, read status) and without
 * (the same sample loop, no soleguard calls); run.sh prints the difference of the two images. */
#include <stdint.h>

#include "soleguard.h"

volatile float sensor[6];
volatile uint32_t sink;

#ifdef WITH_SOLEGUARD
static SoleguardMonitorStorage storage;
#endif

int main(void) {
#ifdef WITH_SOLEGUARD
  SoleguardConfig c;
  SoleguardMonitor *m = 0;
  soleguard_config_default(&c);
  c.sole_shape = SOLEGUARD_SOLE_SHAPE_CIRCLE;
  c.sole_size[0] = 0.12f;
  c.mu = 0.6f;
  if (soleguard_monitor_init(&storage, sizeof storage, &c, &m, 0) != SOLEGUARD_RESULT_OK) return 1;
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
  return 0;
}
