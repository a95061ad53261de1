//! The paper's 6-DOF dynamic model (Section 2, Eqs. 1-51) in its
//! flow-relative form (Eq. 32), the integrators that fly it, the open-loop
//! controller of a work cycle, and the depth-resolved energy model.
//!
//! Conventions are those of `docs/model-notes.md`: NED inertial frame, body
//! b1 forward and b3 down, pitch positive nose up. The state is position X,
//! Euler angles (phi, theta, psi), the flow-relative body velocity v_r and
//! the body angular velocity omega (the current is irrotational, Eq. 12).
//!
//! Two readings of the paper are pinned here (see `docs/model-comparison.md`):
//! - the inertial hydrodynamic force of Eq. 45 is the added-mass term
//!   M_f dv_r/dt already on the left of Eq. 32, so it is not added again to
//!   the external force of Eq. 51;
//! - only the stationary mass carries inertia (Section 2.4: the moving and
//!   ballast masses act through their weight moments, Eqs. 41-44).

use nalgebra::{Matrix3, Matrix6, SVector, Vector3, Vector6};

use super::ModelError;
use super::ocean::{DensityModel, net_mass_kg};
use super::vehicle::Vehicle;

pub mod depth_resolved;
pub mod integrate;
pub mod simulate;

pub use depth_resolved::DepthResolved;
pub use integrate::Integrator;
pub use simulate::{
    CycleSummary, PhaseEnd, SimError, SimMode, SimSample, SimTimes, Simulation, SimulationConfig,
    Simulator,
};

/// The 12-element state: x, y, z (m, NED); phi, theta, psi (rad); u_r, v_r,
/// w_r (m/s, body, relative to the water); p, q, r (rad/s, body).
pub type State = SVector<f64, 12>;

/// Index of depth z in [`State`].
pub const Z: usize = 2;
/// Index of pitch theta in [`State`].
pub const THETA: usize = 4;

/// The actuator positions the model is driven by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInputs {
    /// Variable ballast m_b, kg (positive heavy).
    pub ballast_kg: f64,
    /// Moving-mass position r_p1 along b1, m.
    pub r_p1_m: f64,
    /// Battery rotation xi (Eq. 6), rad; 0 keeps the mass below the axis.
    pub roll_rad: f64,
}

/// Flow-relative speed and angles derived from a state (Eqs. 47-49, 60).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowAngles {
    /// Speed through the water V_r, m/s.
    pub speed_mps: f64,
    /// Attack angle alpha, rad.
    pub alpha_rad: f64,
    /// Sideslip beta, rad.
    pub beta_rad: f64,
    /// Glide angle of the flow-relative velocity above the horizontal, rad
    /// (negative descending); equals theta - alpha in planar flight.
    pub gamma_rad: f64,
}

/// A current that varies with depth only, in the inertial frame. The
/// paper's depth-averaged current is the uniform case, `[f64; 3]`; current
/// fields implement this to be flown through.
pub trait DepthCurrent: Sync {
    /// Current (north, east, down) at depth `depth_m`, m/s.
    fn current_ned_mps(&self, depth_m: f64) -> [f64; 3];
    /// Its depth derivative dV_f/dz, (m/s)/m.
    fn shear_per_s(&self, depth_m: f64) -> [f64; 3];
}

impl DepthCurrent for [f64; 3] {
    #[inline]
    fn current_ned_mps(&self, _depth_m: f64) -> [f64; 3] {
        *self
    }
    #[inline]
    fn shear_per_s(&self, _depth_m: f64) -> [f64; 3] {
        [0.0; 3]
    }
}

/// Stationary-mass inertia J_s estimated from the hull when the vehicle file
/// gives none: a solid cylinder of mass m_s with the displaced volume
/// (m_s + m_p) / rho(0) and a length-to-diameter ratio of 8 (Petrel-II's
/// 1.77 m by 0.22 m), kg m^2 (roll, pitch, yaw).
pub fn estimated_stationary_inertia_kg_m2(vehicle: &Vehicle) -> [f64; 3] {
    let volume = vehicle.hull_mass_kg() / vehicle.environment.density.surface_density_kg_per_m3();
    // V = pi r^2 L with L = 16 r.
    let r = (volume / (16.0 * std::f64::consts::PI)).cbrt();
    let l = 16.0 * r;
    let m = vehicle.mass.stationary_mass_kg;
    let j_axial = 0.5 * m * r * r;
    let j_trans = m * (3.0 * r * r + l * l) / 12.0;
    [j_axial, j_trans, j_trans]
}

/// The mission sensors of Eq. 78 split into continuous ones (one summed
/// power) and sampled ones, as the depth-resolved model and the simulator
/// charge them.
#[derive(Debug, Clone, Default)]
pub(crate) struct SensorLoad {
    /// Summed power of the sensors with dz = 0, W.
    pub continuous_w: f64,
    /// (power W, depth interval m, sample time s) of the sampled sensors.
    pub sampled: Vec<(f64, f64, f64)>,
}

impl SensorLoad {
    pub(crate) fn new(vehicle: &Vehicle) -> Self {
        let mut l = Self::default();
        for s in &vehicle.sensors {
            if s.sample_depth_interval_m == 0.0 {
                l.continuous_w += s.power_w;
            } else {
                l.sampled
                    .push((s.power_w, s.sample_depth_interval_m, s.sample_time_s));
            }
        }
        l
    }

    /// Sampled-sensor energy over `dz_m` of depth crossed at vertical speed
    /// `w_mps` > 0: on for dt of every dz_s + dt |w| of depth (Eq. 78), J.
    #[inline]
    pub(crate) fn sampled_energy_j(&self, dz_m: f64, w_mps: f64) -> f64 {
        self.sampled
            .iter()
            .map(|&(p, dzs, dts)| p * dz_m * dts / (dzs + dts * w_mps))
            .sum()
    }

    /// Sampled-sensor mean power at vertical speed |w| (the same rule per
    /// unit time; on all the time for a zero interval and zero speed), W.
    #[inline]
    pub(crate) fn sampled_power_w(&self, w_abs: f64) -> f64 {
        self.sampled
            .iter()
            .map(|&(p, dz, dt)| {
                let d = dz + dt * w_abs;
                if d > 0.0 { p * dt * w_abs / d } else { p }
            })
            .sum()
    }
}

/// The vehicle's constants for Eq. 32, with the inverse generalized mass
/// computed once. Cheap to clone, `Send + Sync`.
#[derive(Debug, Clone)]
pub struct Dynamics {
    m_s: f64,
    r_s: Vector3<f64>,
    m_p: f64,
    r_p_ecc: f64,
    r_b1: f64,
    hull_mass: f64,
    /// m_s - m_bar, the translational entry of M_s - M_bar (Eq. 20-21).
    m_s_minus_bar: f64,
    k_vh: f64,
    g: f64,
    h: super::vehicle::Hydrodynamics,
    /// M_f + M_s (Eqs. 19, 21, 45).
    mass: Matrix6<f64>,
    mass_inv: Matrix6<f64>,
    density: DensityModel,
    rho0: f64,
    inertia_kg_m2: [f64; 3],
}

#[inline]
fn cross(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    a.cross(b)
}

#[inline]
fn hat(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// R_BI of Eq. 1 (body to inertial) from Euler angles.
#[inline]
pub fn rotation_body_to_inertial(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    Matrix3::new(
        ct * cp,
        sf * st * cp - cf * sp,
        cf * st * cp + sf * sp,
        ct * sp,
        cf * cp + sf * st * sp,
        -sf * cp + cf * st * sp,
        -st,
        sf * ct,
        cf * ct,
    )
}

impl Dynamics {
    /// Builds the model for a vehicle, with its density profile unless
    /// `density` overrides it. J_s comes from the vehicle file, else from
    /// [`estimated_stationary_inertia_kg_m2`].
    pub fn new(vehicle: &Vehicle, density: Option<DensityModel>) -> Result<Self, ModelError> {
        // Validates the vehicle and the density override the same way the ECM does.
        let density = super::glide::GlideModel::new(vehicle, density)?
            .density()
            .clone();
        let m = &vehicle.mass;
        let a = &vehicle.added_mass;
        let m_s = m.stationary_mass_kg;
        let r_s = Vector3::from(m.stationary_mass_offset_m);
        let j = vehicle
            .stationary_inertia
            .map(|j| j.diagonal_kg_m2)
            .unwrap_or_else(|| estimated_stationary_inertia_kg_m2(vehicle));
        // M_s (Eq. 21).
        let rh = hat(&r_s);
        let mut mass = Matrix6::zeros();
        for i in 0..3 {
            mass[(i, i)] = m_s;
        }
        let js = Matrix3::from_diagonal(&Vector3::from(j)) - m_s * rh * rh;
        for r in 0..3 {
            for c in 0..3 {
                mass[(r, c + 3)] = -m_s * rh[(r, c)];
                mass[(r + 3, c)] = m_s * rh[(r, c)];
                mass[(r + 3, c + 3)] = js[(r, c)];
            }
        }
        // M_f (Eq. 45, Table A2).
        mass[(0, 0)] += a.lambda11_kg;
        mass[(1, 1)] += a.lambda22_kg;
        mass[(2, 2)] += a.lambda33_kg;
        mass[(3, 3)] += a.lambda44_kg_m2;
        mass[(4, 4)] += a.lambda55_kg_m2;
        mass[(5, 5)] += a.lambda66_kg_m2;
        mass[(1, 5)] += a.lambda26_kg_m;
        mass[(5, 1)] += a.lambda26_kg_m;
        mass[(2, 4)] += a.lambda35_kg_m;
        mass[(4, 2)] += a.lambda35_kg_m;
        let mass_inv = mass
            .try_inverse()
            .ok_or_else(|| ModelError::InvalidParameter {
                path: "stationary_inertia.diagonal_kg_m2".into(),
                message: "the generalized mass M_f + M_s is singular".into(),
            })?;
        // A mass matrix must be positive definite or the model is unphysical.
        if mass.cholesky().is_none() {
            return Err(ModelError::InvalidParameter {
                path: "added_mass".into(),
                message: "the generalized mass M_f + M_s is not positive definite".into(),
            });
        }
        Ok(Self {
            m_s,
            r_s,
            m_p: m.moving_mass_kg,
            r_p_ecc: m.moving_mass_eccentricity_m,
            r_b1: m.ballast_offset_m,
            hull_mass: vehicle.hull_mass_kg(),
            // m_bar(0) = m_s + m_p (Eq. 34).
            m_s_minus_bar: -m.moving_mass_kg,
            k_vh: m.hull_compressibility_m3_per_m,
            g: vehicle.environment.gravity_mps2,
            h: vehicle.hydrodynamics.clone(),
            mass,
            mass_inv,
            rho0: density.surface_density_kg_per_m3(),
            density,
            inertia_kg_m2: j,
        })
    }

    /// The stationary-mass inertia in use, kg m^2 (roll, pitch, yaw).
    pub fn stationary_inertia_kg_m2(&self) -> [f64; 3] {
        self.inertia_kg_m2
    }

    /// The generalized mass M_f + M_s of Eq. 32.
    pub fn generalized_mass(&self) -> &Matrix6<f64> {
        &self.mass
    }

    /// The density model in use.
    pub fn density(&self) -> &DensityModel {
        &self.density
    }

    /// Net mass Delta m at depth z for ballast m_b (Eq. 40), kg; beyond a
    /// density table's last row the last row's density is used.
    #[inline]
    pub fn net_mass_kg(&self, ballast_kg: f64, depth_m: f64) -> f64 {
        let z = depth_m.max(0.0);
        let rho = self
            .density
            .density_kg_per_m3(z)
            .unwrap_or_else(|| self.density_at_edge(z));
        net_mass_kg(ballast_kg, self.hull_mass, rho, self.rho0, self.k_vh, z)
    }

    fn density_at_edge(&self, z: f64) -> f64 {
        let zmax = self.density.max_depth_m().min(z);
        self.density.density_kg_per_m3(zmax).unwrap_or(self.rho0)
    }

    /// Density at depth, clamped to the model's range, kg/m^3.
    #[inline]
    pub fn density_kg_per_m3(&self, depth_m: f64) -> f64 {
        let z = depth_m.max(0.0);
        self.density
            .density_kg_per_m3(z)
            .unwrap_or_else(|| self.density_at_edge(z))
    }

    /// Speed, attack, sideslip and glide angles of a state.
    pub fn flow_angles(&self, x: &State) -> FlowAngles {
        let vr = Vector3::new(x[6], x[7], x[8]);
        let speed = vr.norm();
        let (alpha, beta) = attack_sideslip(&vr, speed);
        let r = rotation_body_to_inertial(x[3], x[4], x[5]);
        let vi = r * vr;
        let gamma = (-vi.z).atan2(vi.x.hypot(vi.y));
        FlowAngles {
            speed_mps: speed,
            alpha_rad: alpha,
            beta_rad: beta,
            gamma_rad: gamma,
        }
    }

    /// Time derivative of the state (Eqs. 3, 13, 32, 40-51) under actuator
    /// inputs `u` in a uniform current `current_ned_mps` (north, east, down).
    /// `density_depth_m` overrides the depth at which rho(z) and the hull
    /// compression are taken (to hold a glider "at a fixed depth").
    #[inline]
    pub fn derivative(
        &self,
        x: &State,
        u: &ControlInputs,
        current_ned_mps: &Vector3<f64>,
        density_depth_m: Option<f64>,
    ) -> State {
        self.derivative_sheared(x, u, current_ned_mps, &Vector3::zeros(), density_depth_m)
    }

    /// As [`Dynamics::derivative`] in a current that varies with depth:
    /// `current_ned_mps` is V_f at the glider's depth and `shear_per_s` its
    /// depth derivative dV_f/dz. Eq. 31 then gains the change of the current
    /// along the path, R_BI^T (dV_f/dz) dz/dt; only the rigid body's inertia
    /// M_s acts on it (the added mass reacts to the flow-relative
    /// acceleration, and a steady horizontal shear flow does not accelerate
    /// the water, so there is no Froude-Krylov force).
    #[inline]
    pub fn derivative_sheared(
        &self,
        x: &State,
        u: &ControlInputs,
        current_ned_mps: &Vector3<f64>,
        shear_per_s: &Vector3<f64>,
        density_depth_m: Option<f64>,
    ) -> State {
        let (phi, theta, psi) = (x[3], x[4], x[5]);
        let r_bi = rotation_body_to_inertial(phi, theta, psi);
        let vr = Vector3::new(x[6], x[7], x[8]);
        let om = Vector3::new(x[9], x[10], x[11]);
        // Current in the body frame (Eq. 10) and velocity over ground (Eq. 11).
        let vf = r_bi.transpose() * current_ned_mps;
        let v = vr + vf;
        let xdot = r_bi * v; // Eq. 13
        // Euler-angle rates, Eq. 3.
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let ct = if ct.abs() < 1e-9 {
            1e-9_f64.copysign(ct)
        } else {
            ct
        };
        let tt = st / ct;
        let phidot = om.x + sf * tt * om.y + cf * tt * om.z;
        let thetadot = cf * om.y - sf * om.z;
        let psidot = (sf * om.y + cf * om.z) / ct;

        // Gravity direction in the body frame: R_BI^T e3.
        let gb = Vector3::new(-st, sf * ct, cf * ct) * self.g;
        // Net buoyancy (Eqs. 40-41).
        let z = density_depth_m.unwrap_or(x[2]);
        let dm = self.net_mass_kg(u.ballast_kg, z);
        let f_nb = gb * dm;
        // Weight moments of the three masses (Eqs. 6, 42-44).
        let (sx, cx) = u.roll_rad.sin_cos();
        let r_p = Vector3::new(u.r_p1_m, -self.r_p_ecc * sx, self.r_p_ecc * cx);
        let r_b = Vector3::new(self.r_b1, 0.0, 0.0);
        let tau_g = cross(&self.r_s, &(gb * self.m_s))
            + cross(&r_p, &(gb * self.m_p))
            + cross(&r_b, &(gb * u.ballast_kg));
        // Viscous forces and moments in the flow frame (Eq. 46), to the body
        // frame by R_VB (Eqs. 4, 50).
        let speed2 = vr.norm_squared();
        let speed = speed2.sqrt();
        let (alpha, beta) = attack_sideslip(&vr, speed);
        let h = &self.h;
        let f_v = Vector3::new(
            -h.k_d0_kg_per_m - h.k_d_kg_per_m_rad2 * alpha * alpha,
            h.k_beta_kg_per_m_rad * beta,
            -h.k_l0_kg_per_m - h.k_l_kg_per_m_rad * alpha,
        ) * speed2;
        let t_v = Vector3::new(
            h.k_mr_kg_per_rad * beta + h.k_p_kg_s_per_rad * om.x,
            h.k_m0_kg + h.k_m_kg_per_rad * alpha + h.k_q_kg_s_per_rad * om.y,
            h.k_my_kg_per_rad * beta + h.k_r_kg_s_per_rad * om.z,
        ) * speed2;
        let r_vb = flow_to_body(alpha, beta);
        let f = f_nb + r_vb * f_v;
        let tau = tau_g + r_vb * t_v;

        // Eq. 32, term by term.
        let vrg = Vector6::new(vr.x, vr.y, vr.z, om.x, om.y, om.z);
        let hm = self.mass * vrg;
        let (hv, hw) = (
            hm.fixed_rows::<3>(0).into_owned(),
            hm.fixed_rows::<3>(3).into_owned(),
        );
        // -[w^ 0; v_r^ w^] (M_f + M_s) v_r^g
        let mut top = -cross(&om, &hv) + f;
        let mut bot = -(cross(&vr, &hv) + cross(&om, &hw)) + tau;
        // -[w^ 0; (v_r + v_f)^ w^] (M_s - M_bar) v_f^g
        let kv = vf * self.m_s_minus_bar;
        let kw = cross(&self.r_s, &vf) * self.m_s;
        top -= cross(&om, &kv);
        bot -= cross(&(vr + vf), &kv) + cross(&om, &kw);
        // -[0 0; v_f^ 0] (M_s - M_bar) v_r^g
        let lv = vr * self.m_s_minus_bar - cross(&self.r_s, &om) * self.m_s;
        bot -= cross(&vf, &lv);
        // (M_bar - M_s) [v_f x w; 0]
        let vfw = cross(&vf, &om);
        top -= vfw * self.m_s_minus_bar;
        bot -= cross(&self.r_s, &vfw) * self.m_s;
        // -M_s [R_BI^T (dV_f/dz) zdot; 0] (zero in a uniform current).
        if *shear_per_s != Vector3::zeros() {
            let a_f = r_bi.transpose() * (shear_per_s * xdot.z);
            top -= a_f * self.m_s;
            bot -= cross(&self.r_s, &a_f) * self.m_s;
        }
        let rhs = Vector6::new(top.x, top.y, top.z, bot.x, bot.y, bot.z);
        let acc = self.mass_inv * rhs;
        State::from_column_slice(&[
            xdot.x, xdot.y, xdot.z, phidot, thetadot, psidot, acc[0], acc[1], acc[2], acc[3],
            acc[4], acc[5],
        ])
    }

    /// Pitch at rest where the weight moments balance (no flow), rad: where
    /// the glider hangs at the surface before a descent, roll zero.
    pub fn static_pitch_rad(&self, ballast_kg: f64, r_p1_m: f64) -> f64 {
        // 0 = -(m_s r_s1 + m_b r_b1 + m_p r_p1) cos(theta) - (m_s r_s3 + m_p R_p) sin(theta)
        let a = self.m_s * self.r_s.x + ballast_kg * self.r_b1 + self.m_p * r_p1_m;
        let b = self.m_s * self.r_s.z + self.m_p * self.r_p_ecc;
        (-a).atan2(b)
    }
}

/// alpha = atan(w_r / u_r) (Eq. 48, continued by atan2 through u_r < 0) and
/// beta = asin(v_r / V_r) (Eq. 49); both zero at rest.
#[inline]
fn attack_sideslip(vr: &Vector3<f64>, speed: f64) -> (f64, f64) {
    if speed > 0.0 {
        (vr.z.atan2(vr.x), (vr.y / speed).clamp(-1.0, 1.0).asin())
    } else {
        (0.0, 0.0)
    }
}

/// R_VB of Eq. 4 (flow frame to body frame).
#[inline]
fn flow_to_body(alpha: f64, beta: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Matrix3::new(ca * cb, -ca * sb, -sa, sb, cb, 0.0, sa * cb, -sa * sb, ca)
}
