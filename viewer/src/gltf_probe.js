// A test page's probe: three.js's own GLTFLoader and AnimationMixer (the pinned three of
// package-lock.json, bundled by build.sh into tests/assets/gltf_probe.bundle.js), so that a
// test can check that a glTF file plays in three.js as slerp computes it. EXT_meshopt_compression
// is decoded by three's own MeshoptDecoder (examples/jsm/libs/meshopt_decoder.module.js).
//
// window.slerpProbe.load(base64) parses a .glb / embedded .gltf (no network: the bytes come
// from the page) and resolves to {nodes, animations}: the glTF node indices three.js built an
// object for, and each animation's name and duration. pose(animation, times) plays animation
// `animation` (an index) with an AnimationMixer at each time — action.reset(), then
// mixer.setTime(t), then
// scene.updateMatrixWorld(true) — and returns, per time, every node's world position
// ({node index: [x, y, z]}), as three.js composes them.

import { AnimationMixer, LoopOnce, Vector3 } from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { MeshoptDecoder } from "three/addons/libs/meshopt_decoder.module.js";

function bytesOf(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out.buffer;
}

let state = null;

function load(b64) {
  return new Promise((resolve, reject) => {
    new GLTFLoader().setMeshoptDecoder(MeshoptDecoder).parse(
      bytesOf(b64),
      "",
      (gltf) => {
        const byNode = new Map();
        gltf.scene.traverse((obj) => {
          const a = gltf.parser.associations.get(obj);
          if (a && a.nodes !== undefined && !byNode.has(a.nodes)) byNode.set(a.nodes, obj);
        });
        state = { gltf, byNode, mixer: new AnimationMixer(gltf.scene) };
        resolve({
          nodes: [...byNode.keys()].sort((x, y) => x - y),
          animations: gltf.animations.map((c) => ({ name: c.name, duration: c.duration })),
        });
      },
      (err) => reject(new Error(String(err && err.message ? err.message : err))),
    );
  });
}

function pose(animation, times) {
  const { gltf, byNode, mixer } = state;
  mixer.stopAllAction();
  mixer.uncacheRoot(gltf.scene);
  const action = mixer.clipAction(gltf.animations[animation]);
  action.setLoop(LoopOnce, 1);
  action.clampWhenFinished = true; // hold the last key at the end, as glTF says
  const v = new Vector3();
  return times.map((t) => {
    action.reset(); // a LoopOnce action that reached its end is paused: start it afresh
    action.play();
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    const out = {};
    for (const [node, obj] of byNode) {
      obj.getWorldPosition(v);
      out[node] = [v.x, v.y, v.z];
    }
    return out;
  });
}

window.slerpProbe = { ready: true, load, pose };
