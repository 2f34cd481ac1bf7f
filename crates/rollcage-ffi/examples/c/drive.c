/* drive.c: the rollcage C ABI from C.
 *
 * 1. Bad input: null pointers, forged and destroyed handles, wrong struct sizes, NaN
 *    controls, invalid parameters and short buffers each return their error code with
 *    a message (and nothing crashes).
 * 2. The determinism scenario: a sedan runs up the demo scene's jump ramp, turns and
 *    brakes while a second car follows a circle on autopilot. It prints the state hash
 *    and the final states as JSON, which viewer/test/determinism.mjs compares with the
 *    same scenario stepped in wasm. Keep the two scenarios in sync.
 * 3. A crash report: with vehicle contact on, one car drives into another, and the
 *    contact pairs are read back as a host reads them (a query for the count, then a
 *    buffer of that many), to grade a crash sound by the closing speed.
 * 4. Rangefinders: rays fixed to a parked car read the distance to the ground ahead.
 *
 * Build and run: `make ffi-test` (or see the Makefile's ffi-test target).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rollcage.h"

static int failures = 0;
static int passes = 0;

static void expect(const char *what, RcStatus got, RcStatus want) {
  const char *msg = rc_last_error_message();
  if (got != want) {
    fprintf(stderr, "FAIL %s: status %d, expected %d (%s)\n", what, (int)got, (int)want, msg);
    failures++;
  } else if (want != RC_STATUS_OK && (msg == NULL || msg[0] == '\0')) {
    fprintf(stderr, "FAIL %s: status %d but no message\n", what, (int)got);
    failures++;
  } else {
    passes++;
  }
}

#define S(str) str, strlen(str)

static void bad_input_checks(void) {
  RcWorld w = 0;
  RcVehicleState st;
  RcControls c = {0};
  RcParams p;
  double poses[RC_POSE_DOUBLES];

  expect("null scene", rc_world_create(NULL, 4, &w), RC_STATUS_NULL_POINTER);
  expect("null out", rc_world_create(S("demo"), NULL), RC_STATUS_NULL_POINTER);
  expect("unknown scene", rc_world_create(S("moon"), &w), RC_STATUS_UNKNOWN_NAME);
  expect("handle 0", rc_world_step(0, 1.0 / 240.0, 1), RC_STATUS_INVALID_HANDLE);
  expect("forged handle", rc_world_step(0xdeadbeefu, 1.0 / 240.0, 1), RC_STATUS_INVALID_HANDLE);

  expect("create", rc_world_create(S("flat"), &w), RC_STATUS_OK);
  expect("one car", rc_world_set_vehicle_count(w, 1), RC_STATUS_OK);
  expect("state, wrong size", rc_vehicle_get_state(w, 0, &st, sizeof st - 8), RC_STATUS_WRONG_SIZE);
  expect("state, null", rc_vehicle_get_state(w, 0, NULL, sizeof st), RC_STATUS_NULL_POINTER);
  expect("state, index", rc_vehicle_get_state(w, 7, &st, sizeof st), RC_STATUS_INDEX_OUT_OF_RANGE);
  c.steer = NAN;
  expect("NaN steer", rc_vehicle_set_controls(w, 0, &c, sizeof c), RC_STATUS_INVALID_ARGUMENT);
  expect("dt 0", rc_world_step(w, 0.0, 1), RC_STATUS_INVALID_ARGUMENT);
  expect("dt NaN", rc_world_step(w, NAN, 1), RC_STATUS_INVALID_ARGUMENT);
  expect("place NaN", rc_vehicle_place(w, 0, NAN, 0, 0, 0), RC_STATUS_INVALID_ARGUMENT);
  expect("too many cars", rc_world_set_vehicle_count(w, RC_MAX_VEHICLES + 1), RC_STATUS_INVALID_ARGUMENT);
  expect("short pose buffer", rc_world_write_poses(w, 1.0, poses, RC_POSE_DOUBLES - 1), RC_STATUS_BUFFER_TOO_SMALL);
  expect("misaligned buffer",
         rc_world_write_poses(w, 1.0, (double *)((char *)poses + 1), RC_POSE_DOUBLES),
         RC_STATUS_INVALID_ARGUMENT);

  expect("unknown preset", rc_params_preset(S("tank"), &p, sizeof p), RC_STATUS_UNKNOWN_NAME);
  expect("preset", rc_params_preset(S("suv"), &p, sizeof p), RC_STATUS_OK);
  p.mass = -1.0;
  expect("negative mass", rc_world_set_params(w, &p, sizeof p), RC_STATUS_INVALID_PARAMS);
  if (strstr(rc_last_error_message(), "mass") == NULL) {
    fprintf(stderr, "FAIL negative mass: message does not name the field: %s\n", rc_last_error_message());
    failures++;
  }
  p.mass = 2000.0;
  p.drive = 7;
  expect("bad enum", rc_world_set_params(w, &p, sizeof p), RC_STATUS_INVALID_PARAMS);
  p.drive = RC_DRIVE_ALL;
  expect("valid params", rc_world_set_params(w, &p, sizeof p), RC_STATUS_OK);

  expect("destroy", rc_world_destroy(w), RC_STATUS_OK);
  expect("destroy twice", rc_world_destroy(w), RC_STATUS_INVALID_HANDLE);
  expect("use after destroy", rc_world_step(w, 1.0 / 240.0, 1), RC_STATUS_INVALID_HANDLE);
  {
    /* A new world may reuse the slot; the old handle must still be refused. */
    RcWorld w2 = 0;
    expect("create again", rc_world_create(S("flat"), &w2), RC_STATUS_OK);
    expect("stale handle", rc_world_step(w, 1.0 / 240.0, 1), RC_STATUS_INVALID_HANDLE);
    expect("destroy again", rc_world_destroy(w2), RC_STATUS_OK);
  }
}

/* The determinism scenario. Mirrored in viewer/test/determinism.mjs. */
#define DT (1.0 / 240.0)
#define PATH_POINTS 34 /* 2 * (40 + 45) / 5 */

static int check(RcStatus s, const char *what) {
  if (s != RC_STATUS_OK) {
    fprintf(stderr, "FAIL %s: %s\n", what, rc_last_error_message());
    failures++;
    return 0;
  }
  return 1;
}

static void print_state(const RcVehicleState *s) {
  const double *v = (const double *)s;
  size_t n = sizeof *s / sizeof(double);
  printf("[");
  for (size_t i = 0; i < n; i++) printf("%s%.17g", i ? "," : "", v[i]);
  printf("]");
}

static void scenario(void) {
  RcWorld w = 0;
  double path[2 * PATH_POINTS];
  RcControls c = {0};
  RcVehicleState s0, s1;
  uint64_t hash = 0;
  const double pi = 3.14159265358979323846;

  if (!check(rc_world_create(S("demo"), &w), "create demo")) return;
  check(rc_world_set_vehicle_count(w, 2), "two cars");
  check(rc_vehicle_place(w, 0, 0.0, -10.0, 0.0, 0.0), "place car 0");
  check(rc_vehicle_place(w, 1, 0.0, 40.0, pi / 2.0, 0.0), "place car 1");
  {
    /* A rectangle x in [-45, 0], y in [20, 60], counter-clockwise, a point every 5 m:
     * integer coordinates, so C and JS pass the very same doubles. */
    static const int corners[5][2] = {{0, 20}, {0, 60}, {-45, 60}, {-45, 20}, {0, 20}};
    int n = 0;
    for (int side = 0; side < 4; side++) {
      int x0 = corners[side][0], y0 = corners[side][1];
      int x1 = corners[side + 1][0], y1 = corners[side + 1][1];
      int len = abs(x1 - x0) + abs(y1 - y0);
      for (int d = 0; d < len; d += 5) {
        path[2 * n] = x0 + (x1 > x0 ? d : x1 < x0 ? -d : 0);
        path[2 * n + 1] = y0 + (y1 > y0 ? d : y1 < y0 ? -d : 0);
        n++;
      }
    }
  }
  check(rc_world_set_autopilot(w, 1, 1, path, PATH_POINTS, 12.0), "autopilot");

  check(rc_world_step(w, DT, 240), "settle");
  c.throttle = 1.0;
  check(rc_vehicle_set_controls(w, 0, &c, sizeof c), "throttle");
  check(rc_world_step(w, DT, 960), "run up and jump");
  c.throttle = 0.3;
  c.steer = 0.5;
  check(rc_vehicle_set_controls(w, 0, &c, sizeof c), "turn");
  check(rc_world_step(w, DT, 240), "turn");
  c.throttle = 0.0;
  c.steer = 0.0;
  c.brake = 1.0;
  check(rc_vehicle_set_controls(w, 0, &c, sizeof c), "brake");
  check(rc_world_step(w, DT, 240), "brake");

  check(rc_world_state_hash(w, &hash), "hash");
  check(rc_vehicle_get_state(w, 0, &s0, sizeof s0), "state 0");
  check(rc_vehicle_get_state(w, 1, &s1, sizeof s1), "state 1");
  if (!(s0.position[0] > 25.0)) {
    fprintf(stderr, "FAIL scenario: car 0 only reached x = %g (expected past the ramp)\n", s0.position[0]);
    failures++;
  }
  printf("{\"steps\":1680,\"hash\":\"%016llx\",\"states\":[", (unsigned long long)hash);
  print_state(&s0);
  printf(",");
  print_state(&s1);
  printf("]}\n");
  rc_world_destroy(w);
}

static void crash_report(void) {
  RcWorld w = 0;
  RcControls c = {0};
  RcVehicleContactPair pairs[4];
  uint32_t count = 0;
  double hardest = 0.0, impulse = 0.0;

  if (!check(rc_world_create(S("flat"), &w), "create flat")) return;
  check(rc_world_set_vehicle_count(w, 2), "two cars");
  check(rc_vehicle_place(w, 1, 8.0, 0.0, 0.0, 0.0), "a parked car 8 m ahead");
  check(rc_world_set_vehicle_contact(w, 1), "contact on");
  c.throttle = 1.0;
  check(rc_vehicle_set_controls(w, 0, &c, sizeof c), "full throttle");
  for (int step = 0; step < 480; step++) {
    check(rc_world_step(w, DT, 1), "step");
    check(rc_world_vehicle_contact_pairs(w, &count, NULL, 0, 0), "pair count");
    if (count == 0) continue;
    if (count > 4) {
      fprintf(stderr, "FAIL crash: %u pairs between two cars\n", count);
      failures++;
      break;
    }
    check(rc_world_vehicle_contact_pairs(w, &count, pairs, sizeof pairs[0], 4), "pairs");
    for (uint32_t k = 0; k < count; k++) {
      if (pairs[k].approach_speed > hardest) hardest = pairs[k].approach_speed;
      /* The push on car 1 along +x: the impulse on `a` (car 0, the lower index), turned. */
      impulse -= pairs[k].impulse[0];
    }
  }
  /* 5 m of run at 0.45 g: a few m/s when they meet, and car 1 shoved forwards. */
  if (!(hardest > 2.0 && impulse > 0.0)) {
    fprintf(stderr, "FAIL crash: hardest hit %g m/s, impulse on car 1 %g N s\n", hardest, impulse);
    failures++;
  } else {
    fprintf(stderr, "crash: hardest hit at %.2f m/s, %.0f N s into the parked car\n", hardest, impulse);
  }
  rc_world_destroy(w);
}

/* A fan of three rays from the front of a car parked on flat ground, 10 degrees down:
   each meets the ground at the origin's height over the sine of its dip, about 3.2 m
   ahead for the sedan's centre of mass 0.55 m up; a fourth, straight up, meets nothing. */
static void rangefinders(void) {
  RcWorld w = 0;
  RcVehicleState s;
  const double dip = 10.0 * 3.14159265358979323846 / 180.0;
  double origins[12] = {0}, directions[12] = {0}, d[4];

  if (!check(rc_world_create(S("flat"), &w), "create flat")) return;
  check(rc_world_set_vehicle_count(w, 1), "one car");
  check(rc_vehicle_place(w, 0, 0.0, 0.0, 0.0, 0.0), "parked at the origin");
  check(rc_world_step(w, DT, 480), "settle");
  for (int k = 0; k < 3; k++) {
    double yaw = (k - 1) * 0.3;
    directions[3 * k] = cos(yaw) * cos(dip);
    directions[3 * k + 1] = sin(yaw) * cos(dip);
    directions[3 * k + 2] = -sin(dip);
  }
  directions[11] = 1.0;
  check(rc_world_rangefinders(w, origins, directions, 4, 50.0, d, 4), "rangefinders");
  check(rc_vehicle_get_state(w, 0, &s, sizeof s), "state");
  /* 2 %: the body's small pitch and roll at rest tilt the rays a little. */
  double want = s.position[2] / sin(dip);
  int near = 1;
  for (int k = 0; k < 3; k++) near = near && fabs(d[k] - want) < 0.02 * want;
  if (!near || !isinf(d[3])) {
    fprintf(stderr, "FAIL rangefinders: %g %g %g %g, expected %g three times and inf\n", d[0], d[1], d[2], d[3], want);
    failures++;
  } else {
    passes++;
    fprintf(stderr, "rangefinders: %.3f %.3f %.3f m ahead and down, nothing up\n", d[0], d[1], d[2]);
  }
  rc_world_destroy(w);
}

int main(void) {
  if (rc_abi_version() != RC_ABI_VERSION) {
    fprintf(stderr, "FAIL: library ABI %u, header ABI %u\n", rc_abi_version(), RC_ABI_VERSION);
    return 1;
  }
  bad_input_checks();
  scenario();
  crash_report();
  rangefinders();
  fprintf(stderr, "ffi C example: %d passed, %d failed\n", passes, failures);
  return failures ? 1 : 0;
}
