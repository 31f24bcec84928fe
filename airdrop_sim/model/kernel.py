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


# 3-vectors travel as tuples inside the kernel: numba keeps them on the stack, where
# small numpy arrays would each cost a heap allocation.

def vec(a, at):
    return (a[at], a[at + 1], a[at + 2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a, k):
    return (a[0] * k, a[1] * k, a[2] * k)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def mv(m, v):
    """m @ v for a 3x3 array m."""
    return (m[0, 0] * v[0] + m[0, 1] * v[1] + m[0, 2] * v[2],
            m[1, 0] * v[0] + m[1, 1] * v[1] + m[1, 2] * v[2],
            m[2, 0] * v[0] + m[2, 1] * v[1] + m[2, 2] * v[2])


def mtv(m, v):
    """m.T @ v for a 3x3 array m."""
    return (m[0, 0] * v[0] + m[1, 0] * v[1] + m[2, 0] * v[2],
            m[0, 1] * v[0] + m[1, 1] * v[1] + m[2, 1] * v[2],
            m[0, 2] * v[0] + m[1, 2] * v[1] + m[2, 2] * v[2])


def skew(a):
    """[a]x as a 3x3 array, so that skew(a) @ b == cross(a, b)."""
    out = np.zeros((3, 3))
    out[0, 1] = -a[2]
    out[0, 2] = a[1]
    out[1, 0] = a[2]
    out[1, 2] = -a[0]
    out[2, 0] = -a[1]
    out[2, 1] = a[0]
    return out


def put_product(a, row, col, m1, m2, k):
    """a[row:row+3, col:col+3] += k * m1 @ m2 (3x3 arrays)."""
    for i in range(3):
        for j in range(3):
            a[row + i, col + j] += k * (m1[i, 0] * m2[0, j] + m1[i, 1] * m2[1, j]
                                        + m1[i, 2] * m2[2, j])


def put_product_t(a, row, col, m1, m2, k):
    """a[row:row+3, col:col+3] += k * m1 @ m2.T (3x3 arrays)."""
    for i in range(3):
        for j in range(3):
            a[row + i, col + j] += k * (m1[i, 0] * m2[j, 0] + m1[i, 1] * m2[j, 1]
                                        + m1[i, 2] * m2[j, 2])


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


def quat_rate_into(x, at, w, xdot):
    """xdot[at:at+4] = dq/dt of the quaternion x[at:at+4] for body rates w (body frame)."""
    q0, q1, q2, q3 = x[at], x[at + 1], x[at + 2], x[at + 3]
    xdot[at] = -0.5 * (q1 * w[0] + q2 * w[1] + q3 * w[2])
    xdot[at + 1] = 0.5 * (q0 * w[0] + q2 * w[2] - q3 * w[1])
    xdot[at + 2] = 0.5 * (q0 * w[1] + q3 * w[0] - q1 * w[2])
    xdot[at + 3] = 0.5 * (q0 * w[2] + q1 * w[1] - q2 * w[0])


def relative_rotation_vector(r_rel):
    """Rotation vector [rad] of the rotation matrix r_rel (payload -> canopy)."""
    tr = r_rel[0, 0] + r_rel[1, 1] + r_rel[2, 2]
    c = max(-1.0, min(1.0, 0.5 * (tr - 1.0)))
    angle = math.acos(c)
    v = (r_rel[2, 1] - r_rel[1, 2], r_rel[0, 2] - r_rel[2, 0], r_rel[1, 0] - r_rel[0, 1])
    s = math.sin(angle)
    if s < 1e-9:
        return scale(v, 0.5)    # small-angle limit: (R - R^T)/2 -> [phi]x
    return scale(v, angle / (2.0 * s))


def canopy_air_loads(v_air_frd, rates_frd, brake_left, brake_right, rho, p):
    """Canopy force and moment at the aero reference point, canopy frame.

    Returns (force [N], moment about the reference point [N m], airspeed, alpha, beta, qbar);
    force and moment are 3-tuples.
    """
    u, v, w = v_air_frd[0], v_air_frd[1], v_air_frd[2]
    speed = math.sqrt(u * u + v * v + w * w)
    if speed < 1e-9:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0, 0.0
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
    lift_x = c_lift * w / uw if uw > 1e-9 else 0.0
    lift_z = -c_lift * u / uw if uw > 1e-9 else 0.0
    force = (qs * (-c_drag * u / speed + lift_x), qs * (-c_drag * v / speed + c_side),
             qs * (-c_drag * w / speed + lift_z))
    moment = (qs * span * c_roll, qs * chord * c_pitch, qs * span * c_yaw)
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
    wind_c = vec(env, ENV_WIND_CANOPY_NED_AT)
    wind_b = vec(env, ENV_WIND_PAYLOAD_NED_AT)
    g = p[GRAVITY_AT]
    v_j = vec(x, JOINT_VELOCITY_NED_AT)
    wc = vec(x, CANOPY_RATES_FRD_AT)
    wb = vec(x, PAYLOAD_RATES_FRD_AT)
    rc = quat_to_dcm(x[CANOPY_QUAT_AT:CANOPY_QUAT_AT + 4])
    rb = quat_to_dcm(x[PAYLOAD_QUAT_AT:PAYLOAD_QUAT_AT + 4])

    # Canopy mass properties (structure plus the weightless enclosed air), apparent mass.
    m_s = p[STRUCT_MASS_AT]
    cg_s = vec(p, STRUCT_CG_AT)
    m_c = cst[0]
    rho_c = vec(cst, 1)
    i_c = cst[4:13].reshape((3, 3))
    f_diag = vec(cst, 13)
    m_diag = vec(cst, 16)
    rho_m = vec(p, AM_CENTER_AT)
    v_rel_c = mtv(rc, sub(v_j, wind_c))      # joint velocity through the air, canopy frame
    v_m = add(v_rel_c, cross(wc, rho_m))
    mom_f = (f_diag[0] * v_m[0], f_diag[1] * v_m[1], f_diag[2] * v_m[2])
    t_am = cross(wc, v_rel_c)
    f_am0 = sub((f_diag[0] * t_am[0], f_diag[1] * t_am[1], f_diag[2] * t_am[2]),
                cross(wc, mom_f))
    d_m = sub(rho_m, rho_c)

    # Canopy air loads at the reference point A.
    rho_a = vec(p, AERO_POINT_AT)
    v_a = add(v_rel_c, cross(wc, rho_a))
    bl = controls[BRAKE_LEFT_AT]
    br = controls[BRAKE_RIGHT_AT]
    f_aero, m_aero_a, speed, alpha, beta, qbar = canopy_air_loads(v_a, wc, bl, br, rho, p)
    v_j_c = mtv(rc, v_j)
    v_a_inertial = add(v_j_c, cross(wc, rho_a))
    power_aero = dot(f_aero, v_a_inertial) + dot(m_aero_a, wc)
    fcx, fcy, fcz = f_aero
    mc = add(m_aero_a, cross(sub(rho_a, rho_c), f_aero))
    mcx, mcy, mcz = mc

    # Suspension lines: slender cylinders, drag of the velocity normal to the lines.
    ex, ey, ez = vec(p, LINE_DIRECTION_AT)
    line_len = p[LINE_LENGTH_AT]
    wind_b_c = mtv(rc, wind_b)
    wind_c_c = mtv(rc, wind_c)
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
        fcx += fx
        fcy += fy
        fcz += fz
        lx, ly, lz = rx - rho_c[0], ry - rho_c[1], rz - rho_c[2]
        mcx += ly * fz - lz * fy
        mcy += lz * fx - lx * fz
        mcz += lx * fy - ly * fx
        power_aero += fx * vix + fy * viy + fz * viz

    # Canopy structure weight acts at the structure's own mass centre.
    w_s = (m_s * g * rc[2, 0], m_s * g * rc[2, 1], m_s * g * rc[2, 2])   # R_c^T (0, 0, m g)
    m_w = cross(sub(cg_s, rho_c), w_s)
    f_canopy = (fcx + w_s[0], fcy + w_s[1], fcz + w_s[2])
    m_canopy = (mcx + m_w[0], mcy + m_w[1], mcz + m_w[2])

    # Payload: drag at its mass centre.
    m_b = p[PAYLOAD_MASS_AT]
    rho_b = vec(p, PAYLOAD_CG_AT)
    i_b = p[PAYLOAD_INERTIA_AT:PAYLOAD_INERTIA_AT + 9].reshape((3, 3))
    v_b_in = add(mtv(rb, v_j), cross(wb, rho_b))
    v_b = sub(v_b_in, mtv(rb, wind_b))
    k_b = -0.5 * rho * p[PAYLOAD_DRAG_AREA_AT] * math.sqrt(dot(v_b, v_b))
    f_b = scale(v_b, k_b)
    power_aero += dot(f_b, v_b_in)

    # Joint spring-damper on the relative rotation (payload w.r.t. canopy).
    r_rel = np.empty((3, 3))                 # rc^T rb: payload -> canopy
    for i in range(3):
        for j in range(3):
            r_rel[i, j] = rc[0, i] * rb[0, j] + rc[1, i] * rb[1, j] + rc[2, i] * rb[2, j]
    phi = relative_rotation_vector(r_rel)
    w_rel = sub(wb, mtv(r_rel, wc))
    tau_b = (-(p[JOINT_STIFFNESS_AT] * phi[0] + p[JOINT_DAMPING_AT] * w_rel[0]),
             -(p[JOINT_STIFFNESS_AT + 1] * phi[1] + p[JOINT_DAMPING_AT + 1] * w_rel[1]),
             -(p[JOINT_STIFFNESS_AT + 2] * phi[2] + p[JOINT_DAMPING_AT + 2] * w_rel[2]))
    tau_c = scale(mv(r_rel, tau_b), -1.0)
    power_joint = dot(tau_b, w_rel)

    # The 12x12 system; unknowns a_J (NED), dw_c (canopy), dw_b (payload), F_J (NED).
    a = np.zeros((12, 12))
    b = np.empty(12)
    sk_b = skew(rho_b)
    sk_c = skew(rho_c)
    sk_m = skew(rho_m)
    sk_d = skew(d_m)
    # payload translation, NED
    put_product(a, 0, 6, rb, sk_b, -m_b)
    for i in range(3):
        a[i, i] = m_b
        a[i, 9 + i] = -1.0
    ww = mv(rb, cross(wb, cross(wb, rho_b)))
    fb_n = mv(rb, f_b)
    b[0] = fb_n[0] - m_b * ww[0]
    b[1] = fb_n[1] - m_b * ww[1]
    b[2] = fb_n[2] + m_b * g - m_b * ww[2]
    # canopy translation, canopy frame
    cc = cross(wc, cross(wc, rho_c))
    for i in range(3):
        for j in range(3):
            a[3 + i, j] = (m_c + f_diag[i]) * rc[j, i]
            a[3 + i, 3 + j] = -(m_c * sk_c[i, j] + f_diag[i] * sk_m[i, j])
            a[3 + i, 9 + j] = rc[j, i]
        b[3 + i] = f_canopy[i] - m_c * cc[i] + f_am0[i]
    # payload rotation about its mass centre, payload frame
    put_product_t(a, 6, 9, sk_b, rb, 1.0)
    gyro_b = cross(wb, mv(i_b, wb))
    for i in range(3):
        for j in range(3):
            a[6 + i, 6 + j] = i_b[i, j]
        b[6 + i] = tau_b[i] - gyro_b[i]
    # canopy rotation about its mass centre, canopy frame
    sk_di_f = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            sk_di_f[i, j] = sk_d[i, j] * f_diag[j]
    put_product_t(a, 9, 0, sk_di_f, rc, 1.0)
    put_product(a, 9, 3, sk_di_f, sk_m, -1.0)
    put_product_t(a, 9, 9, sk_c, rc, -1.0)
    for i in range(3):
        a[9 + i, 3 + i] += m_diag[i]
        for j in range(3):
            a[9 + i, 3 + j] += i_c[i, j]
    gyro_c = cross(wc, mv(i_c, wc))
    gyro_m = cross(wc, (m_diag[0] * wc[0], m_diag[1] * wc[1], m_diag[2] * wc[2]))
    munk = (0.0, 0.0, 0.0)
    if p[MUNK_AT] > 0.5:
        munk = cross(v_m, mom_f)
    lever_am = mv(sk_d, f_am0)
    for i in range(3):
        b[9 + i] = (m_canopy[i] + tau_c[i] - gyro_c[i] - gyro_m[i] - munk[i] + lever_am[i])

    solve_in_place(a, b)

    xdot[JOINT_POSITION_NED_AT:JOINT_POSITION_NED_AT + 3] = x[JOINT_VELOCITY_NED_AT:JOINT_VELOCITY_NED_AT + 3]
    xdot[JOINT_VELOCITY_NED_AT:JOINT_VELOCITY_NED_AT + 3] = b[0:3]
    quat_rate_into(x, CANOPY_QUAT_AT, wc, xdot)
    quat_rate_into(x, PAYLOAD_QUAT_AT, wb, xdot)
    xdot[CANOPY_RATES_FRD_AT:CANOPY_RATES_FRD_AT + 3] = b[3:6]
    xdot[PAYLOAD_RATES_FRD_AT:PAYLOAD_RATES_FRD_AT + 3] = b[6:9]

    aux[AUX_JOINT_FORCE_NED_AT:AUX_JOINT_FORCE_NED_AT + 3] = b[9:12]
    aux[AUX_AIRSPEED_AT] = speed
    aux[AUX_ALPHA_AT] = alpha
    aux[AUX_BETA_AT] = beta
    aux[AUX_DYNAMIC_PRESSURE_AT] = qbar
    aux[AUX_AERO_POWER_AT] = power_aero
    aux[AUX_JOINT_POWER_AT] = power_joint
    aux[AUX_FLUID_ENERGY_AT] = 0.5 * (dot(v_m, mom_f) + m_diag[0] * wc[0] * wc[0]
                                      + m_diag[1] * wc[1] * wc[1] + m_diag[2] * wc[2] * wc[2])
    aux[AUX_CANOPY_MASS_AT] = m_c


def normalise_quaternions(x):
    for at in (CANOPY_QUAT_AT, PAYLOAD_QUAT_AT):
        n = math.sqrt(x[at] ** 2 + x[at + 1] ** 2 + x[at + 2] ** 2 + x[at + 3] ** 2)
        for k in range(4):
            x[at + k] /= n


def rk4_step(x, controls, env, p, dt):
    """One classical RK4 step with controls and environment held over the step."""
    n = x.shape[0]
    k = np.empty((4, n))
    xs = np.empty(n)
    aux = np.empty(AUX_SIZE)
    cst = canopy_constants(env[ENV_DENSITY_AT], p)
    rhs_core(x, controls, env, p, cst, k[0], aux)
    for i in range(n):
        xs[i] = x[i] + 0.5 * dt * k[0, i]
    rhs_core(xs, controls, env, p, cst, k[1], aux)
    for i in range(n):
        xs[i] = x[i] + 0.5 * dt * k[1, i]
    rhs_core(xs, controls, env, p, cst, k[2], aux)
    for i in range(n):
        xs[i] = x[i] + dt * k[2, i]
    rhs_core(xs, controls, env, p, cst, k[3], aux)
    out = np.empty(n)
    for i in range(n):
        out[i] = x[i] + (dt / 6.0) * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
    normalise_quaternions(out)
    return out


def rk4_steps(x, controls, env, p, dt, n_steps):
    """n RK4 steps with constant controls and environment; returns the final state."""
    out = x.copy()
    for _ in range(n_steps):
        out = rk4_step(out, controls, env, p, dt)
    return out
