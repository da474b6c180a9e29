// three.js as an independent glTF player: loads FILE.glb with GLTFLoader,
// plays its animation with an AnimationMixer and reads every vertex at
// every frame with getVertexPosition (morph targets and skinning applied),
// then compares with FILE.pc2 written by mpca-dec.
//   node three_play.mjs FILE.glb FILE.pc2 [TOLERANCE]
// Prints the max error over the bounding-box diagonal; exits 1 above
// TOLERANCE (default 1e-4).
import { readFileSync } from 'node:fs';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const [glbPath, pc2Path, toleranceText] = process.argv.slice(2);
const tolerance = toleranceText ? Number(toleranceText) : 1e-4;

function readPc2(path) {
  const b = readFileSync(path);
  if (b.toString('latin1', 0, 11) !== 'POINTCACHE2') throw new Error(`${path}: not a PC2 file`);
  const points = b.readInt32LE(16), rate = b.readFloatLE(24), samples = b.readInt32LE(28);
  const data = new Float32Array(b.buffer.slice(b.byteOffset + 32, b.byteOffset + 32 + points * samples * 12));
  return { points, samples, rate, data };
}

const pc2 = readPc2(pc2Path);
const bytes = readFileSync(glbPath);
const gltf = await new Promise((resolve, reject) =>
  new GLTFLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length), '', resolve, reject));

let mesh = null;
gltf.scene.traverse((o) => { if (o.isMesh || o.isPoints) mesh = o; });
if (!mesh) throw new Error('no mesh in the glTF scene');
const count = mesh.geometry.attributes.position.count;
if (count !== pc2.points) throw new Error(`glTF has ${count} vertices, PC2 ${pc2.points}`);

const mixer = new THREE.AnimationMixer(gltf.scene);
if (gltf.animations.length) {
  // Played once and held: a looping action would wrap the last frame to 0.
  const action = mixer.clipAction(gltf.animations[0]);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
}
const clip = gltf.animations[0];
// Frame times: the glTF input accessor holds them; read them back from the
// clip's first track so no frame rate has to be assumed.
const times = clip ? clip.tracks[0].times : new Float32Array([0]);
if (times.length !== pc2.samples) throw new Error(`glTF has ${times.length} keyframes, PC2 ${pc2.samples}`);

const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (let i = 0; i < pc2.data.length; ++i) {
  lo[i % 3] = Math.min(lo[i % 3], pc2.data[i]);
  hi[i % 3] = Math.max(hi[i % 3], pc2.data[i]);
}
const diagonal = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1;

const v = new THREE.Vector3();
let worst = 0, worstFrame = 0;
for (let f = 0; f < times.length; ++f) {
  mixer.setTime(times[f]);
  gltf.scene.updateMatrixWorld(true);
  for (let i = 0; i < count; ++i) {
    mesh.getVertexPosition(i, v);
    v.applyMatrix4(mesh.matrixWorld);
    const o = (f * count + i) * 3;
    const e = Math.max(Math.abs(v.x - pc2.data[o]), Math.abs(v.y - pc2.data[o + 1]), Math.abs(v.z - pc2.data[o + 2]));
    if (e > worst) { worst = e; worstFrame = f; }
  }
}
const relative = worst / diagonal;
console.log(`${glbPath}: three.js r${THREE.REVISION} over ${times.length} frames x ${count} vertices: ` +
            `max error ${relative.toExponential(2)} of the bbox diagonal (frame ${worstFrame}); bar ${tolerance}`);
process.exit(relative <= tolerance ? 0 : 1);
