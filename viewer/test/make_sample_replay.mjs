// Writes a synthetic but format-valid hitflux replay (format version 1) for the viewer's own tests:
// an 8-link arm yaws about its base so that its end effector sweeps along +x, strikes a 0.4 kg box
// on a table at t = 1 s, and the box slides (decelerated by friction) while yawing a little;
// 2.5 s of simulated time at 50 frames per second.
//
// usage: node test/make_sample_replay.mjs OUT.json [--striker sphere|block] [--flux PHI]
//   --striker  striker shape (default sphere)
//   --flux     approximate flux at impact in m/s (default 0.6); scales the swing speed

import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';

const usage = 'usage: node test/make_sample_replay.mjs OUT.json [--striker sphere|block] [--flux PHI]';

function parseArguments(argv) {
  const options = { out: null, striker: 'sphere', flux: 0.6 };
  for (let i = 0; i < argv.length; ++i) {
    const arg = argv[i];
    if (arg === '--striker') options.striker = argv[++i];
    else if (arg === '--flux') options.flux = Number(argv[++i]);
    else if (arg.startsWith('--') || options.out !== null) throw new Error(`unexpected argument '${arg}'`);
    else options.out = arg;
  }
  if (options.out === null) throw new Error('missing OUT.json');
  if (options.striker !== 'sphere' && options.striker !== 'block') {
    throw new Error(`--striker must be sphere or block, not '${options.striker}'`);
  }
  if (!(options.flux > 0 && options.flux < 3)) throw new Error('--flux must be in (0, 3) m/s');
  return options;
}

// --- small vector helpers (arrays of 3 numbers) ---
const add = (a, b) => a.map((v, i) => v + b[i]);
const sub = (a, b) => a.map((v, i) => v - b[i]);
const scale = (a, s) => a.map((v) => v * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.sqrt(dot(a, a));
const normalize = (a) => scale(a, 1 / norm(a));

// Unit quaternion [w, x, y, z] of the rotation whose matrix has columns ex, ey, ez (orthonormal).
function quaternionFromAxes(ex, ey, ez) {
  const [m00, m10, m20] = ex;
  const [m01, m11, m21] = ey;
  const [m02, m12, m22] = ez;
  const trace = m00 + m11 + m22;
  let q;
  if (trace > 0) {
    const s = 2 * Math.sqrt(trace + 1);
    q = [0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s];
  } else if (m00 > m11 && m00 > m22) {
    const s = 2 * Math.sqrt(1 + m00 - m11 - m22);
    q = [(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s];
  } else if (m11 > m22) {
    const s = 2 * Math.sqrt(1 + m11 - m00 - m22);
    q = [(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s];
  } else {
    const s = 2 * Math.sqrt(1 + m22 - m00 - m11);
    q = [(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s];
  }
  return scale(q, 1 / Math.hypot(...q));
}

// --- the synthetic arm ---
const frameRate = 50;
const duration = 2.5;
const contactTime = 1.0;
const boxMass = 0.4;
const linkLengths = [0.15, 0.19, 0.21, 0.19, 0.21, 0.19, 0.081, 0.07];
const linkRadii = [0.07, 0.065, 0.06, 0.06, 0.055, 0.05, 0.045, 0.035];

// Pitch of each link from the vertical, in the arm's vertical plane (rad): a column, a shoulder
// leaning forward, a forearm reaching down and a wrist pointing at the table. The shoulder nods
// slowly so that the motion is not a rigid rotation.
function linkPitches(t) {
  const shoulder = (55 + 4 * Math.sin((2 * Math.PI * t) / duration)) * (Math.PI / 180);
  const forearm = 118 * (Math.PI / 180);
  const wrist = 150 * (Math.PI / 180);
  return [0, 0, shoulder, shoulder, forearm, forearm, wrist, wrist];
}

// Base yaw (rad): the yaw rate rises and falls as sin^2 over [0, 2] s, peaking at the impact
// (t = 1 s), when the yaw is -pi/2 so that the end effector, on the -y side, moves along +x.
function yaw(t, peakRate) {
  const s = Math.min(t, 2);
  return -Math.PI / 2 + peakRate * (s / 2 - Math.sin(Math.PI * s) / (2 * Math.PI) - 0.5);
}

// The L + 1 = 9 link points (base first, end effector last) at time t.
function linkPoints(t, peakRate) {
  const psi = yaw(t, peakRate);
  const radial = [Math.cos(psi), Math.sin(psi), 0];
  const points = [[0, 0, 0]];
  linkPitches(t).forEach((pitch, i) => {
    const step = add(scale(radial, Math.sin(pitch) * linkLengths[i]), [0, 0, Math.cos(pitch) * linkLengths[i]]);
    points.push(add(points[points.length - 1], step));
  });
  return points;
}

const endEffector = (t, peakRate) => linkPoints(t, peakRate).at(-1);
const velocity = (t, peakRate, h = 1e-5) =>
  scale(sub(endEffector(t + h, peakRate), endEffector(t - h, peakRate)), 1 / (2 * h));

// Directional inertia along the hitting direction: rises from 1.2 to 2.4 kg before the impact
// (an "increasing inertia" strategy), then relaxes.
function lambdaH(t) {
  const s = Math.min(Math.max(t / contactTime, 0), 1);
  const rise = s * s * (3 - 2 * s);
  return t <= contactTime ? 1.2 + 1.2 * rise : 2.4 - 0.6 * (1 - Math.exp(-(t - contactTime) / 0.3));
}

function makeReplay(options) {
  // The peak yaw rate that gives the requested flux at impact (eq. 7: phi = |v| / (1 + m_o / lambda_h)).
  const radiusAtContact = Math.hypot(...endEffector(contactTime, 1).slice(0, 2));
  const speedAtContact = options.flux * (1 + boxMass / lambdaH(contactTime));
  const peakRate = speedAtContact / radiusAtContact;

  const strikerRadius = 0.03;
  const striker = options.striker === 'sphere'
    ? { shape: 'sphere', radius: strikerRadius }
    : { shape: 'block', size: [0.04, 0.1, 0.05] };
  const strikerReach = options.striker === 'sphere' ? strikerRadius : striker.size[0] / 2;

  // The hitting line passes through the end effector at impact, along its horizontal velocity.
  const contactPoint = endEffector(contactTime, peakRate);
  const contactVelocity = velocity(contactTime, peakRate);
  const direction = normalize([contactVelocity[0], contactVelocity[1], 0]);
  const boxSize = [0.1, 0.1, 0.1];
  const boxStart = add(contactPoint, scale(direction, strikerReach + boxSize[0] / 2));
  const tableTop = boxStart[2] - boxSize[2] / 2;
  const tableSize = [1.2, 1.0, tableTop];
  const tablePosition = [boxStart[0] + 0.35, boxStart[1], tableTop / 2];
  const boxYaw0 = Math.atan2(direction[1], direction[0]);

  // After the impact the box slides along the hitting direction at the impact flux, decelerated
  // by Coulomb friction (mu = 0.15), and yaws by 0.3 rad per metre travelled.
  const boxSpeed0 = options.flux;
  const deceleration = 0.15 * 9.81;
  const slideTime = boxSpeed0 / deceleration;
  function boxPose(t) {
    const s = Math.min(Math.max(t - contactTime, 0), slideTime);
    const travel = boxSpeed0 * s - 0.5 * deceleration * s * s;
    const half = (boxYaw0 + 0.3 * travel) / 2;
    return [...add(boxStart, scale(direction, travel)), Math.cos(half), 0, 0, Math.sin(half)];
  }

  const frameCount = Math.round(duration * frameRate) + 1;
  const frames = {
    time: [], link_points: [], tool_quaternion: [], boxes: [], virtual_end_effector: [],
    lambda_h: [], effective_mass: [], speed: [], flux: [],
    stein_divergence: options.striker === 'sphere' ? [] : null,
  };
  for (let k = 0; k < frameCount; ++k) {
    const t = k / frameRate;
    const points = linkPoints(t, peakRate);
    const ee = points.at(-1);
    // Tool frame: z along the last link, x along the horizontal tangent of the swing.
    const ez = normalize(sub(ee, points.at(-2)));
    const psi = yaw(t, peakRate);
    const tangent = [-Math.sin(psi), Math.cos(psi), 0];
    const ex = normalize(sub(tangent, scale(ez, dot(tangent, ez))));
    const ey = cross(ez, ex);
    const speed = norm(velocity(t, peakRate));
    const lambda = lambdaH(t);

    frames.time.push(t);
    frames.link_points.push(points.flat());
    frames.tool_quaternion.push(quaternionFromAxes(ex, ey, ez));
    frames.boxes.push([boxPose(t)]);
    // The virtual end effector: the end effector's projection onto the hitting line.
    frames.virtual_end_effector.push(add(contactPoint, scale(direction, dot(sub(ee, contactPoint), direction))));
    frames.lambda_h.push(lambda);
    frames.effective_mass.push((lambda * boxMass) / (lambda + boxMass));
    frames.speed.push(speed);
    frames.flux.push(speed / (1 + boxMass / lambda));
    if (frames.stein_divergence) frames.stein_divergence.push(0.05 + 0.02 * Math.cos(t));
  }

  return {
    format: 'hitflux-replay',
    version: 1,
    robot: 'synthetic8',
    title: `synthetic sample: ${options.striker} striker, desired flux ${options.flux} m/s`,
    frame_rate: frameRate,
    links: linkRadii.map((radius, i) => ({ name: `link_${i + 1}`, radius })),
    striker,
    table: { size: tableSize, position: tablePosition },
    boxes: [{ size: boxSize }],
    hitting_line: { point: contactPoint, direction },
    contact: { frame: Math.round(contactTime * frameRate), time: contactTime },
    frames,
  };
}

try {
  const options = parseArguments(process.argv.slice(2));
  const replay = makeReplay(options);
  mkdirSync(dirname(options.out), { recursive: true });
  writeFileSync(options.out, JSON.stringify(replay) + '\n');
  console.log(`wrote ${options.out}: ${replay.frames.time.length} frames, ${replay.links.length} links, ` +
    `${replay.striker.shape} striker, contact at frame ${replay.contact.frame}`);
} catch (error) {
  console.error(`make_sample_replay: ${error.message}\n${usage}`);
  process.exit(1);
}
