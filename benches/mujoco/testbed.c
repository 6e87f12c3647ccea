// The braked_slope scenario on a MuJoCo model of the same testbed (testbed.xml), timed, for
// the real-time-factor ratio of issue 7. Run by benches/mujoco/compare.sh, which builds this
// against the libmujoco of the `mujoco` wheel on PyPI.
//
// What runs per step mirrors testbed-sim's step loop without recording: the leg's load servo
// (potentiometer feedback, gain 0.02 m/(N·s), feed-forward l tan θ θ̇) moving the spring's rest
// length, the hip servo along its sweep, the carriage braked hard while the foot settles and
// then at brake + bearing friction, the soil force on the foot base as an applied wrench, and
// one mj_step at dt = 1 ms.
//
// The soil is a stand-in of about the same per-step cost as testbed-sim's (which is 2 % of its
// step), not its trench model: one elastic-plastic cell with Bekker yield (k_c/b + k_φ) zⁿ and
// damping for the normal force, and for the horizontal force Mohr–Coulomb with a
// Janosi–Hanamoto mobilisation over K plus a Rankine passive force mobilised over j_m. The
// values are braked_slope's: soil viking-vl1 of assets/soils.toml (c 1.6 kPa, φ 18°, ρ 1150
// kg/m³, k_c 1400, k_φ 8.2e5, n 1, K 0.018 m on 0.01 m², analogue values as recorded there),
// SAFER-1's 10 × 12.5 mm foot at 0.63 N, Mars gravity, bin tilted 10°, brake 0.3 N.
//
// Usage: testbed_mujoco MODEL.xml [REPEATS] [bare]. Prints one line per repeat: the loop's wall
// time, its real-time factor, and the outcome (max sinkage, carriage travel) as a sanity check.
// With `bare`, the mechanism alone: no limits, friction, spring, damping, actuator or soil, the
// same gravity, and nothing but mj_step per step, like `examples/rapier_chain.rs` in rapier.

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s MODEL.xml [REPEATS]\n", argv[0]);
    return 2;
  }
  int repeats = argc > 2 ? atoi(argv[2]) : 10;
  char err[1000];
  mjModel* m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "loading %s: %s\n", argv[1], err);
    return 1;
  }
  mjData* d = mj_makeData(m);

  const double pi = 3.14159265358979323846;
  const double deg = pi / 180.0;
  // Scenario (braked_slope.toml).
  const double dt = 0.001, duration = 3.0, g = 3.7207, tilt = 10 * deg;
  const double release = 1.5, brake = 0.3, bearing = 0.05, settle_brake = 1e3;
  const double hip_start = -6 * deg, hip_end = 6 * deg, hip_rate = 11.46 * deg, hip_kv = 20;
  const double spring_k = 500, load_set = 0.63, servo_gain = 0.02, clearance = 0.002;
  // Soil viking-vl1 and the SAFER-1 foot (see the header).
  const double c = 1600, phi = 18 * deg, rho = 1150, kc = 1400, kphi = 8.2e5, n = 1.0;
  const double b = 0.010, l = 0.0125, area = b * l, leg_width = 0.002;
  const double k_shear = 0.018 * sqrt(area / 0.01), jm = 0.5e-3, ke = 5e7, cn = 8e4;
  const double kp = pow(tan(pi / 4 + phi / 2), 2), gamma = rho * g;

  int rail = mj_name2id(m, mjOBJ_JOINT, "rail"), hip = mj_name2id(m, mjOBJ_JOINT, "hip");
  int spring = mj_name2id(m, mjOBJ_JOINT, "leg_spring");
  int site = mj_name2id(m, mjOBJ_SITE, "foot_base"), hip_body = mj_name2id(m, mjOBJ_BODY, "hip_link");
  int carriage = mj_name2id(m, mjOBJ_BODY, "carriage");
  if (rail < 0 || hip < 0 || spring < 0 || site < 0 || hip_body < 0 || carriage < 0) {
    fprintf(stderr, "%s: missing a joint, body or site the testbed needs\n", argv[1]);
    return 1;
  }
  int foot_body = m->site_bodyid[site];
  int rail_dof = m->jnt_dofadr[rail], hip_dof = m->jnt_dofadr[hip], spring_dof = m->jnt_dofadr[spring];
  int hip_q = m->jnt_qposadr[hip], spring_q = m->jnt_qposadr[spring], rail_q = m->jnt_qposadr[rail];
  m->opt.timestep = dt;
  m->opt.gravity[0] = -g * sin(tilt);
  m->opt.gravity[1] = 0;
  m->opt.gravity[2] = -g * cos(tilt);
  // Rail height: the foot base `clearance` above the soil with the hip at its start angle.
  m->body_pos[3 * carriage + 2] = 0.02 + (0.2 + 0.1 + 0.008 + 0.003) * cos(hip_start) + clearance;
  long steps = lround(duration / dt);

  if (argc > 3 && strcmp(argv[3], "bare") == 0) {
    for (int i = 0; i < m->njnt; i++) {
      m->jnt_limited[i] = 0;
      m->jnt_stiffness[i] = 0;
    }
    for (int i = 0; i < m->nv; i++) {
      m->dof_frictionloss[i] = 0;
      m->dof_damping[i] = 0;
    }
    for (int i = 0; i < m->nu; i++) {
      m->actuator_gainprm[i * mjNGAIN] = 0;
      m->actuator_biasprm[i * mjNBIAS + 1] = 0;
      m->actuator_biasprm[i * mjNBIAS + 2] = 0;
    }
    for (int r = 0; r < repeats; r++) {
      mj_resetData(m, d);
      double t0 = now();
      for (long k = 0; k < steps; k++) mj_step(m, d);
      double wall = now() - t0;
      printf("mujoco %s bare chain: %ld steps in %.2f ms, real-time factor %.1f; foot at z = %.3f m\n",
             mj_versionString(), steps, wall * 1e3, duration / wall, d->site_xpos[3 * site + 2]);
    }
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
  }

  for (int r = 0; r < repeats; r++) {
    mj_resetData(m, d);
    d->qpos[hip_q] = hip_start;
    d->ctrl[0] = hip_start;
    double base = 0, sp = 0, j = 0, max_sinkage = 0, t = 0;
    int in_contact = 0;
    mj_forward(m, d);
    double x0 = d->qpos[rail_q];
    double t0 = now();
    for (long k = 0; k < steps; k++) {
      // Carriage: braked hard while the foot settles, then brake + bearing friction.
      m->dof_frictionloss[rail_dof] = (t < release ? settle_brake : brake) + bearing;
      // Hip servo along the sweep: F = kp (θt − θ) + kv (ωt − ω); MuJoCo's position actuator
      // gives kp (θt − θ) − kv ω, the kv ωt term is applied.
      double angle = hip_start, rate = 0;
      if (t >= release) {
        angle = hip_start + hip_rate * (t - release);
        rate = hip_rate;
        if (angle >= hip_end) {
          angle = hip_end;
          rate = 0;
        }
      }
      d->ctrl[0] = angle;
      d->qfrc_applied[hip_dof] = hip_kv * rate;
      // Leg load servo on the potentiometer, with the flat-stroke feed-forward.
      double load = spring_k * (base - d->qpos[spring_q]);
      const double* p = d->site_xpos + 3 * site;
      const double* h = d->xpos + 3 * hip_body;
      double length = sqrt((h[0] - p[0]) * (h[0] - p[0]) + (h[2] - p[2]) * (h[2] - p[2]));
      base += (servo_gain * (load_set - load) + length * tan(angle) * rate) * dt;
      m->qpos_spring[spring_q] = base;
      (void)spring_dof;

      // Soil stand-in on the foot base.
      double vel[6];
      mj_objectVelocity(m, d, mjOBJ_SITE, site, vel, 0);
      double z = -p[2], zdot = -vel[5], vx = vel[3];
      double f[3] = {0, 0, 0};
      if (z > 0 && z > sp) {
        in_contact = 1;
        double yield = (kc / b + kphi) * pow(z, n), trial = ke * (z - sp), sigma;
        if (trial >= yield) {
          sigma = yield;
          if (z - yield / ke > sp) sp = z - yield / ke;
        } else {
          sigma = trial > 0 ? trial : 0;
        }
        double normal = area * (sigma + cn * zdot);
        if (normal < 0) normal = 0;
        j += vx * dt;
        double aj = fabs(j);
        double ho = (c * area + normal * tan(phi)) * -expm1(-aj / k_shear);
        double passive = (0.5 * gamma * z * z * kp + 2 * c * z * sqrt(kp)) * (b + leg_width);
        double horizontal = ho + passive * -expm1(-aj / jm);
        f[0] = j > 0 ? -horizontal : (j < 0 ? horizontal : 0);
        f[2] = normal;
        if (z > max_sinkage) max_sinkage = z;
      } else if (in_contact) {
        in_contact = 0;
        j = 0;
      }
      double* xf = d->xfrc_applied + 6 * foot_body;
      const double* com = d->xipos + 3 * foot_body;
      double arm[3] = {p[0] - com[0], p[1] - com[1], p[2] - com[2]};
      xf[0] = f[0];
      xf[1] = f[1];
      xf[2] = f[2];
      xf[3] = arm[1] * f[2] - arm[2] * f[1];
      xf[4] = arm[2] * f[0] - arm[0] * f[2];
      xf[5] = arm[0] * f[1] - arm[1] * f[0];

      mj_step(m, d);
      t += dt;
    }
    double wall = now() - t0;
    printf("mujoco %s: %ld steps in %.2f ms, real-time factor %.1f; max sinkage %.2f mm, carriage travel %.2f mm\n",
           mj_versionString(), steps, wall * 1e3, duration / wall, max_sinkage * 1e3,
           (d->qpos[rail_q] - x0) * 1e3);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
