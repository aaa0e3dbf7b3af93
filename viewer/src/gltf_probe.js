// A test page's probe: three.js's own GLTFLoader and AnimationMixer (the pinned three of
// package-lock.json, bundled by build.sh into tests/assets/gltf_probe.bundle.js), so that a
// test can check that a glTF file plays in three.js as slerp computes it.
//
// window.slerpProbe.load(base64) parses a .glb / embedded .gltf (no network: the bytes come
// from the page) and resolves to {nodes, animations}: the glTF node indices three.js built an
// object for, and each animation's name and duration. pose(animation, times) plays animation
// `animation` (an index) with an AnimationMixer at each time — action.reset(), then
// mixer.setTime(t), then
// scene.updateMatrixWorld(true) — and returns, per time, every node's world position
// ({node index: [x, y, z]}), as three.js composes them.
//
// For slerp.edit's tests: subclip(tracks, startFrame, endFrame, fps) runs
// AnimationUtils.subclip on tracks given as {name, type: "quaternion" | "vector", times,
// values} and returns the result's tracks the same way; additive(objects, tracks,
// referenceFrame, fps, weight, times) gives each object {name, position, quaternion, scale}
// its base transform, makes the tracks' clip additive (AnimationUtils.makeClipAdditive) and
// plays it with an AnimationMixer at `weight`, returning every object's local transform at
// each time.

import {
  AnimationClip,
  AnimationMixer,
  AnimationUtils,
  LoopOnce,
  Object3D,
  QuaternionKeyframeTrack,
  Vector3,
  VectorKeyframeTrack,
} from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

function bytesOf(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out.buffer;
}

let state = null;

function load(b64) {
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(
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

function clipOf(tracks, name) {
  return new AnimationClip(
    name,
    -1,
    tracks.map((t) =>
      t.type === "quaternion"
        ? new QuaternionKeyframeTrack(t.name, t.times, t.values)
        : new VectorKeyframeTrack(t.name, t.times, t.values),
    ),
  );
}

function subclip(tracks, startFrame, endFrame, fps) {
  const sub = AnimationUtils.subclip(clipOf(tracks, "clip"), "sub", startFrame, endFrame, fps);
  return sub.tracks.map((t) => ({
    name: t.name,
    times: Array.from(t.times),
    values: Array.from(t.values),
  }));
}

function additive(objects, tracks, referenceFrame, fps, weight, times) {
  const root = new Object3D();
  const byName = new Map();
  for (const o of objects) {
    const x = new Object3D();
    x.name = o.name;
    x.position.fromArray(o.position);
    x.quaternion.fromArray(o.quaternion);
    x.scale.fromArray(o.scale);
    root.add(x);
    byName.set(o.name, x);
  }
  const clip = AnimationUtils.makeClipAdditive(clipOf(tracks, "add"), referenceFrame, undefined, fps);
  const mixer = new AnimationMixer(root);
  const action = mixer.clipAction(clip);
  action.setLoop(LoopOnce, 1);
  action.clampWhenFinished = true;
  return times.map((t) => {
    action.reset();
    action.setEffectiveWeight(weight);
    action.play();
    mixer.setTime(t);
    const out = {};
    for (const [n, x] of byName) {
      out[n] = {
        position: x.position.toArray(),
        quaternion: x.quaternion.toArray(),
        scale: x.scale.toArray(),
      };
    }
    return out;
  });
}

window.slerpProbe = { ready: true, load, pose, subclip, additive };
