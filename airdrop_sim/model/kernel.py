"""The 9-DoF right-hand side: canopy and payload joined at the confluence point.

Written in the subset of numpy that numba compiles, so the same source serves as the
pure-numpy reference and (through ``airdrop_sim.model.accelerate``) as the compiled
kernel.  Inputs are flat arrays laid out by ``state`` and ``packed``.

Formulation (after Slegers & Costello 2003; seed 002 section 3.2): the unknowns
``[a_J (NED), dω_c (canopy FRD), dω_b (payload FRD), F_J (NED)]`` — joint acceleration,
both angular accelerations and the joint constraint force on the payload — solve one
12x12 linear system each evaluation, built from

* payload translation (NED):   m_b a_b = F_b + m_b g + F_J
* canopy translation (canopy):  m_c a_c = F_c + F_lines + m_s g - F_J + F_am
* payload rotation about its mass centre, canopy rotation about its mass centre,

with the joint kinematics a_i = a_J + R_i (dω_i x ρ_i + ω_i x ω_i x ρ_i).  ``m_c`` holds
the canopy structure and the air enclosed in its cells (weightless: its buoyancy
cancels its weight).  The apparent mass acts at its centre M in Kirchhoff form,
F_am = -(d/dt P + ω x P), P = I_F v_M, with M_am = -(I_M dω + ω x I_M ω) and,
optionally, the steady Munk moment -v_M x P (off by default: static pitching-moment
data already contain it).  The wind's own acceleration is neglected in F_am.
"""

import math

import numpy as np

from airdrop_sim.model.packed import (
    AERO_POINT_AT, AIR_CENTROID_AT, AIR_INERTIA_PER_RHO_AT, AIR_VOLUME_AT,
    AM_CENTER_AT, AM_ROT_PER_RHO_AT, AM_TRANS_PER_RHO_AT, AREA_AT,
    AUX_AERO_POWER_AT, AUX_AIRSPEED_AT, AUX_ALPHA_AT, AUX_BETA_AT, AUX_CANOPY_MASS_AT,
    AUX_DYNAMIC_PRESSURE_AT, AUX_FLUID_ENERGY_AT, AUX_JOINT_FORCE_NED_AT,
    AUX_JOINT_POWER_AT, AUX_SIZE,
    C_DRAG_0, C_DRAG_ALPHA2, C_DRAG_BRAKE, C_LIFT_0, C_LIFT_ALPHA, C_LIFT_BRAKE,
    C_PITCH_0, C_PITCH_ALPHA, C_PITCH_BRAKE, C_PITCH_Q, C_ROLL_BETA, C_ROLL_BRAKE,
    C_ROLL_P, C_ROLL_R, C_SIDE_BETA, C_YAW_BETA, C_YAW_BRAKE, C_YAW_P, C_YAW_R,
    CHORD_AT, COEFF_AT, GRAVITY_AT, JOINT_DAMPING_AT, JOINT_STIFFNESS_AT,
    LINE_DIRECTION_AT, LINE_LENGTH_AT, LINE_POINTS, LINE_STATIONS_AT, LINE_WEIGHTS_AT,
    MUNK_AT, PAYLOAD_CG_AT, PAYLOAD_DRAG_AREA_AT, PAYLOAD_INERTIA_AT, PAYLOAD_MASS_AT,
    SPAN_AT, STRUCT_CG_AT, STRUCT_INERTIA_AT, STRUCT_MASS_AT,
)
from airdrop_sim.model.state import (
    BRAKE_LEFT_AT, BRAKE_RIGHT_AT, CANOPY_QUAT_AT, CANOPY_RATES_FRD_AT,
    ENV_DENSITY_AT, ENV_WIND_CANOPY_NED_AT, ENV_WIND_PAYLOAD_NED_AT,
    JOINT_POSITION_NED_AT, JOINT_VELOCITY_NED_AT, PAYLOAD_QUAT_AT, PAYLOAD_RATES_FRD_AT,
    STATE_SIZE,
)

MIN_AIRSPEED_MPS = 0.1   # below this the rate derivatives are not defined


def cross(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


def skew(a):
    """[a]x, so that skew(a) @ b == cross(a, b)."""
    out = np.zeros((3, 3))
    out[0, 1] = -a[2]
    out[0, 2] = a[1]
    out[1, 0] = a[2]
    out[1, 2] = -a[0]
    out[2, 0] = -a[1]
    out[2, 1] = a[0]
    return out


def mm3(a, b):
    """3x3 matrix product (written out: numba's @ calls BLAS, slow at this size)."""
    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
    return out


def mv3(a, v):
    out = np.empty(3)
    for i in range(3):
        out[i] = a[i, 0] * v[0] + a[i, 1] * v[1] + a[i, 2] * v[2]
    return out


def mtv3(a, v):
    """a.T @ v."""
    out = np.empty(3)
    for i in range(3):
        out[i] = a[0, i] * v[0] + a[1, i] * v[1] + a[2, i] * v[2]
    return out


def solve_in_place(a, b):
    """Solve a x = b by Gaussian elimination with partial pivoting; b becomes x."""
    n = b.shape[0]
    for k in range(n):
        piv = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                piv = i
        if big == 0.0:
            raise ZeroDivisionError('singular 9-DoF mass matrix')
        if piv != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[piv, j]
                a[piv, j] = tmp
            tmp = b[k]
            b[k] = b[piv]
            b[piv] = tmp
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            f = a[i, k] * inv
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
                b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= a[k, j] * b[j]
        b[k] = s / a[k, k]


def quat_to_dcm(q):
    """Body -> NED rotation matrix of a scalar-first quaternion (normalised here)."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    r = np.empty((3, 3))
    r[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[0, 1] = 2.0 * (x * y - w * z)
    r[0, 2] = 2.0 * (x * z + w * y)
    r[1, 0] = 2.0 * (x * y + w * z)
    r[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[1, 2] = 2.0 * (y * z - w * x)
    r[2, 0] = 2.0 * (x * z - w * y)
    r[2, 1] = 2.0 * (y * z + w * x)
    r[2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return r


def quat_rate(q, w):
    """dq/dt for body rates w (body frame)."""
    out = np.empty(4)
    out[0] = -0.5 * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2])
    out[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1])
    out[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2])
    out[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])
    return out


def relative_rotation_vector(r_rel):
    """Rotation vector [rad] of the rotation matrix r_rel (payload -> canopy)."""
    tr = r_rel[0, 0] + r_rel[1, 1] + r_rel[2, 2]
    c = max(-1.0, min(1.0, 0.5 * (tr - 1.0)))
    angle = math.acos(c)
    v = np.empty(3)
    v[0] = r_rel[2, 1] - r_rel[1, 2]
    v[1] = r_rel[0, 2] - r_rel[2, 0]
    v[2] = r_rel[1, 0] - r_rel[0, 1]
    s = math.sin(angle)
    if s < 1e-9:
        return 0.5 * v          # small-angle limit: (R - R^T)/2 -> [phi]x
    return v * (angle / (2.0 * s))


def canopy_air_loads(v_air_frd, rates_frd, brake_left, brake_right, rho, p):
    """Canopy force and moment at the aero reference point, canopy frame.

    Returns (force [N], moment about the reference point [N m], airspeed, alpha, beta, qbar).
    """
    u, v, w = v_air_frd[0], v_air_frd[1], v_air_frd[2]
    speed = math.sqrt(u * u + v * v + w * w)
    force = np.zeros(3)
    moment = np.zeros(3)
    if speed < 1e-9:
        return force, moment, 0.0, 0.0, 0.0, 0.0
    alpha = math.atan2(w, u)
    beta = math.asin(max(-1.0, min(1.0, v / speed)))
    c = p[COEFF_AT:COEFF_AT + 19]
    d_sym = 0.5 * (brake_left + brake_right)
    d_asym = brake_right - brake_left
    c_lift = c[C_LIFT_0] + c[C_LIFT_ALPHA] * alpha + c[C_LIFT_BRAKE] * d_sym
    c_drag = c[C_DRAG_0] + c[C_DRAG_ALPHA2] * alpha * alpha + c[C_DRAG_BRAKE] * d_sym
    c_side = c[C_SIDE_BETA] * beta
    span = p[SPAN_AT]
    chord = p[CHORD_AT]
    v_ref = max(speed, MIN_AIRSPEED_MPS)
    pn = rates_frd[0] * span / (2.0 * v_ref)
    qn = rates_frd[1] * chord / (2.0 * v_ref)
    rn = rates_frd[2] * span / (2.0 * v_ref)
    c_roll = (c[C_ROLL_BETA] * beta + c[C_ROLL_P] * pn + c[C_ROLL_R] * rn
              + c[C_ROLL_BRAKE] * d_asym)
    c_pitch = (c[C_PITCH_0] + c[C_PITCH_ALPHA] * alpha + c[C_PITCH_Q] * qn
               + c[C_PITCH_BRAKE] * d_sym)
    c_yaw = (c[C_YAW_BETA] * beta + c[C_YAW_P] * pn + c[C_YAW_R] * rn
             + c[C_YAW_BRAKE] * d_asym)
    qbar = 0.5 * rho * speed * speed
    qs = qbar * p[AREA_AT]
    uw = math.sqrt(u * u + w * w)
    # Drag opposes the air velocity; lift is normal to it in the symmetry plane.
    force[0] = qs * (-c_drag * u / speed + (c_lift * w / uw if uw > 1e-9 else 0.0))
    force[1] = qs * (-c_drag * v / speed + c_side)
    force[2] = qs * (-c_drag * w / speed - (c_lift * u / uw if uw > 1e-9 else 0.0))
    moment[0] = qs * span * c_roll
    moment[1] = qs * chord * c_pitch
    moment[2] = qs * span * c_yaw
    return force, moment, speed, alpha, beta, qbar


CST_SIZE = 20   # canopy mass [0], mass centre [1:4], inertia [4:13], I_F diag [13:16], I_M diag [16:19]


def canopy_constants(rho, p):
    """Density-dependent canopy properties: structure + enclosed air, apparent mass."""
    cst = np.empty(CST_SIZE)
    m_s = p[STRUCT_MASS_AT]
    cg_s = p[STRUCT_CG_AT:STRUCT_CG_AT + 3]
    m_air = rho * p[AIR_VOLUME_AT]
    cg_air = p[AIR_CENTROID_AT:AIR_CENTROID_AT + 3]
    m_c = m_s + m_air
    rho_c = (m_s * cg_s + m_air * cg_air) / m_c
    d_s = cg_s - rho_c
    d_a = cg_air - rho_c
    eye = np.eye(3)
    i_c = (p[STRUCT_INERTIA_AT:STRUCT_INERTIA_AT + 9].reshape((3, 3))
           + m_s * (np.dot(d_s, d_s) * eye - np.outer(d_s, d_s))
           + rho * p[AIR_INERTIA_PER_RHO_AT:AIR_INERTIA_PER_RHO_AT + 9].reshape((3, 3))
           + m_air * (np.dot(d_a, d_a) * eye - np.outer(d_a, d_a)))
    cst[0] = m_c
    cst[1:4] = rho_c
    cst[4:13] = i_c.ravel()
    for k in range(3):
        cst[13 + k] = rho * p[AM_TRANS_PER_RHO_AT + k]
        cst[16 + k] = rho * p[AM_ROT_PER_RHO_AT + k]
    cst[19] = rho
    return cst


def rhs_into(x, controls, env, p, xdot, aux):
    """Fill xdot (state derivative) and aux (named in ``packed``) for state x."""
    rhs_core(x, controls, env, p, canopy_constants(env[ENV_DENSITY_AT], p), xdot, aux)


def rhs_core(x, controls, env, p, cst, xdot, aux):
    """rhs_into with the density-dependent canopy constants already computed."""
    rho = env[ENV_DENSITY_AT]
    wind_c = env[ENV_WIND_CANOPY_NED_AT:ENV_WIND_CANOPY_NED_AT + 3]
    wind_b = env[ENV_WIND_PAYLOAD_NED_AT:ENV_WIND_PAYLOAD_NED_AT + 3]
    g = p[GRAVITY_AT]
    g_ned = np.zeros(3)
    g_ned[2] = g

    v_j = x[JOINT_VELOCITY_NED_AT:JOINT_VELOCITY_NED_AT + 3]
    qc = x[CANOPY_QUAT_AT:CANOPY_QUAT_AT + 4]
    qb = x[PAYLOAD_QUAT_AT:PAYLOAD_QUAT_AT + 4]
    wc = x[CANOPY_RATES_FRD_AT:CANOPY_RATES_FRD_AT + 3]
    wb = x[PAYLOAD_RATES_FRD_AT:PAYLOAD_RATES_FRD_AT + 3]
    rc = quat_to_dcm(qc)
    rb = quat_to_dcm(qb)
    rct = rc.T.copy()
    rbt = rb.T.copy()

    # Canopy mass properties: structure plus the (weightless) enclosed air.
    m_s = p[STRUCT_MASS_AT]
    cg_s = p[STRUCT_CG_AT:STRUCT_CG_AT + 3]
    m_c = cst[0]
    rho_c = cst[1:4]
    i_c = cst[4:13].reshape((3, 3))
    eye = np.eye(3)

    # Apparent mass at its centre M.
    i_f = np.zeros((3, 3))
    i_m = np.zeros((3, 3))
    for k in range(3):
        i_f[k, k] = cst[13 + k]
        i_m[k, k] = cst[16 + k]
    rho_m = p[AM_CENTER_AT:AM_CENTER_AT + 3]
    v_rel_c = mv3(rct, v_j - wind_c)              # joint velocity through the air, canopy frame
    v_m = v_rel_c + cross(wc, rho_m)
    mom_f = mv3(i_f, v_m)
    f_am0 = mv3(i_f, cross(wc, v_rel_c)) - cross(wc, mom_f)
    d_m = rho_m - rho_c

    # Canopy air loads at the reference point A.
    rho_a = p[AERO_POINT_AT:AERO_POINT_AT + 3]
    v_a = v_rel_c + cross(wc, rho_a)
    bl = controls[BRAKE_LEFT_AT]
    br = controls[BRAKE_RIGHT_AT]
    f_aero, m_aero_a, speed, alpha, beta, qbar = canopy_air_loads(v_a, wc, bl, br, rho, p)
    v_a_inertial = mv3(rct, v_j) + cross(wc, rho_a)
    power_aero = np.dot(f_aero, v_a_inertial) + np.dot(m_aero_a, wc)
    m_canopy = m_aero_a + cross(rho_a - rho_c, f_aero)
    f_canopy = f_aero.copy()

    # Suspension lines: slender cylinders, drag of the velocity normal to the lines.
    e_line = p[LINE_DIRECTION_AT:LINE_DIRECTION_AT + 3]
    line_len = p[LINE_LENGTH_AT]
    wind_b_c = mv3(rct, wind_b)
    wind_c_c = mv3(rct, wind_c)
    v_j_c = mv3(rct, v_j)
    ex, ey, ez = e_line[0], e_line[1], e_line[2]
    for k in range(LINE_POINTS):
        s = p[LINE_STATIONS_AT + k]
        frac = s / line_len
        rx, ry, rz = s * ex, s * ey, s * ez
        # inertial velocity of the line station, then through the local air
        vix = v_j_c[0] + wc[1] * rz - wc[2] * ry
        viy = v_j_c[1] + wc[2] * rx - wc[0] * rz
        viz = v_j_c[2] + wc[0] * ry - wc[1] * rx
        vx = vix - ((1.0 - frac) * wind_b_c[0] + frac * wind_c_c[0])
        vy = viy - ((1.0 - frac) * wind_b_c[1] + frac * wind_c_c[1])
        vz = viz - ((1.0 - frac) * wind_b_c[2] + frac * wind_c_c[2])
        along = vx * ex + vy * ey + vz * ez
        nx, ny, nz = vx - along * ex, vy - along * ey, vz - along * ez
        k_drag = -0.5 * rho * p[LINE_WEIGHTS_AT + k] * math.sqrt(nx * nx + ny * ny + nz * nz)
        fx, fy, fz = k_drag * nx, k_drag * ny, k_drag * nz
        f_canopy[0] += fx
        f_canopy[1] += fy
        f_canopy[2] += fz
        lx, ly, lz = rx - rho_c[0], ry - rho_c[1], rz - rho_c[2]
        m_canopy[0] += ly * fz - lz * fy
        m_canopy[1] += lz * fx - lx * fz
        m_canopy[2] += lx * fy - ly * fx
        power_aero += fx * vix + fy * viy + fz * viz

    # Canopy structure weight acts at the structure's own mass centre.
    w_s = m_s * mv3(rct, g_ned)
    f_canopy += w_s
    m_canopy += cross(cg_s - rho_c, w_s)

    # Payload: drag at its mass centre.
    m_b = p[PAYLOAD_MASS_AT]
    rho_b = p[PAYLOAD_CG_AT:PAYLOAD_CG_AT + 3]
    i_b = p[PAYLOAD_INERTIA_AT:PAYLOAD_INERTIA_AT + 9].reshape((3, 3))
    v_b_in = mv3(rbt, v_j) + cross(wb, rho_b)
    v_b = v_b_in - mv3(rbt, wind_b)
    vb = math.sqrt(np.dot(v_b, v_b))
    f_b = -0.5 * rho * p[PAYLOAD_DRAG_AREA_AT] * vb * v_b
    power_aero += np.dot(f_b, v_b_in)

    # Joint spring-damper on the relative rotation (payload w.r.t. canopy).
    r_rel = mm3(rct, rb)
    phi = relative_rotation_vector(r_rel)
    w_rel = wb - mtv3(r_rel, wc)
    tau_b = np.zeros(3)
    for k in range(3):
        tau_b[k] = -(p[JOINT_STIFFNESS_AT + k] * phi[k] + p[JOINT_DAMPING_AT + k] * w_rel[k])
    tau_c = -mv3(r_rel, tau_b)
    power_joint = np.dot(tau_b, w_rel)

    # The 12x12 system.
    a = np.zeros((12, 12))
    b = np.zeros(12)
    sk_b = skew(rho_b)
    sk_c = skew(rho_c)
    sk_m = skew(rho_m)
    sk_d = skew(d_m)
    sk_di_f = mm3(sk_d, i_f)
    a[0:3, 0:3] = m_b * eye
    a[0:3, 6:9] = -m_b * mm3(rb, sk_b)
    a[0:3, 9:12] = -eye
    b[0:3] = mv3(rb, f_b) + m_b * g_ned - m_b * mv3(rb, cross(wb, cross(wb, rho_b)))

    a[3:6, 0:3] = mm3(m_c * eye + i_f, rct)
    a[3:6, 3:6] = -(m_c * sk_c + mm3(i_f, sk_m))
    a[3:6, 9:12] = rct
    b[3:6] = f_canopy - m_c * cross(wc, cross(wc, rho_c)) + f_am0

    a[6:9, 6:9] = i_b
    a[6:9, 9:12] = mm3(sk_b, rbt)
    b[6:9] = tau_b - cross(wb, mv3(i_b, wb))

    a[9:12, 0:3] = mm3(sk_di_f, rct)
    a[9:12, 3:6] = i_c + i_m - mm3(sk_di_f, sk_m)
    a[9:12, 9:12] = -mm3(sk_c, rct)
    munk = np.zeros(3)
    if p[MUNK_AT] > 0.5:
        munk = cross(v_m, mom_f)
    b[9:12] = (m_canopy + tau_c - cross(wc, mv3(i_c, wc)) - cross(wc, mv3(i_m, wc)) - munk
               + mv3(sk_d, f_am0))

    solve_in_place(a, b)
    sol = b

    xdot[JOINT_POSITION_NED_AT:JOINT_POSITION_NED_AT + 3] = v_j
    xdot[JOINT_VELOCITY_NED_AT:JOINT_VELOCITY_NED_AT + 3] = sol[0:3]
    xdot[CANOPY_QUAT_AT:CANOPY_QUAT_AT + 4] = quat_rate(qc, wc)
    xdot[PAYLOAD_QUAT_AT:PAYLOAD_QUAT_AT + 4] = quat_rate(qb, wb)
    xdot[CANOPY_RATES_FRD_AT:CANOPY_RATES_FRD_AT + 3] = sol[3:6]
    xdot[PAYLOAD_RATES_FRD_AT:PAYLOAD_RATES_FRD_AT + 3] = sol[6:9]

    aux[AUX_JOINT_FORCE_NED_AT:AUX_JOINT_FORCE_NED_AT + 3] = sol[9:12]
    aux[AUX_AIRSPEED_AT] = speed
    aux[AUX_ALPHA_AT] = alpha
    aux[AUX_BETA_AT] = beta
    aux[AUX_DYNAMIC_PRESSURE_AT] = qbar
    aux[AUX_AERO_POWER_AT] = power_aero
    aux[AUX_JOINT_POWER_AT] = power_joint
    aux[AUX_FLUID_ENERGY_AT] = 0.5 * (np.dot(v_m, mom_f) + np.dot(wc, mv3(i_m, wc)))
    aux[AUX_CANOPY_MASS_AT] = m_c


def normalise_quaternions(x):
    for at in (CANOPY_QUAT_AT, PAYLOAD_QUAT_AT):
        n = math.sqrt(x[at] ** 2 + x[at + 1] ** 2 + x[at + 2] ** 2 + x[at + 3] ** 2)
        for k in range(4):
            x[at + k] /= n


def rk4_step(x, controls, env, p, dt):
    """One classical RK4 step with controls and environment held over the step."""
    k1 = np.empty(STATE_SIZE)
    k2 = np.empty(STATE_SIZE)
    k3 = np.empty(STATE_SIZE)
    k4 = np.empty(STATE_SIZE)
    aux = np.empty(AUX_SIZE)
    cst = canopy_constants(env[ENV_DENSITY_AT], p)
    rhs_core(x, controls, env, p, cst, k1, aux)
    rhs_core(x + 0.5 * dt * k1, controls, env, p, cst, k2, aux)
    rhs_core(x + 0.5 * dt * k2, controls, env, p, cst, k3, aux)
    rhs_core(x + dt * k3, controls, env, p, cst, k4, aux)
    out = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    normalise_quaternions(out)
    return out


def rk4_steps(x, controls, env, p, dt, n_steps):
    """n RK4 steps with constant controls and environment; returns the final state."""
    out = x.copy()
    for _ in range(n_steps):
        out = rk4_step(out, controls, env, p, dt)
    return out
