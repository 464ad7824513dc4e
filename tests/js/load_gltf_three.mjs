// Loads a glTF asset with three.js' GLTFLoader under node, as a game or web client would, and
// prints what the client sees as one JSON line: vertex and index counts, attributes, the UV range,
// which material maps are set and the sizes of their images.
// Usage: node load_gltf_three.mjs FILE(.glb|.gltf)
// Node has no image decoder, so the loader's image step is replaced by reading the PNG bytes it
// hands over and checking their signature and IHDR size; everything else is GLTFLoader's own.
// Exit 0 when the asset loads, 1 when it does not.
import { readFile } from 'node:fs/promises';
import { resolveObjectURL } from 'node:buffer';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

globalThis.self = globalThis;  // GLTFLoader reads self.URL for embedded images

// FileLoader reports progress with the DOM's ProgressEvent, which node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

// The files beside a .gltf (its .bin buffer) come through fetch(); node's fetch has no file: URLs.
const nativeFetch = globalThis.fetch;
globalThis.fetch = async (input, init) => {
  const url = typeof input === 'string' ? input : input.url;
  if (url.startsWith('file:')) return new Response(await readFile(fileURLToPath(url)));
  return nativeFetch(input, init);
};

function pngSize(bytes) {
  const signature = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
  if (bytes.length < 24 || signature.some((b, i) => bytes[i] !== b)) throw new Error('not a PNG image');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  return { width: view.getUint32(16), height: view.getUint32(20) };
}

// The image step: blob URLs (images in a .glb buffer) or files next to a .gltf.
const pngLoader = {
  load(url, onLoad, _onProgress, onError) {
    const bytes = url.startsWith('blob:')
      ? resolveObjectURL(url).arrayBuffer().then((b) => new Uint8Array(b))
      : readFile(fileURLToPath(url)).then((b) => new Uint8Array(b));
    bytes.then((b) => {
      const size = pngSize(b);
      const texture = new THREE.Texture({ ...size, data: b });
      texture.userData.size = size;
      onLoad(texture);
    }).catch(onError);
  },
};

const file = process.argv[2];
try {
  const data = await readFile(file);
  const loader = new GLTFLoader();
  loader.register((parser) => {
    parser.textureLoader = pngLoader;
    return { name: 'rectatlas_png_header' };
  });
  const gltf = await loader.parseAsync(
    data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength),
    pathToFileURL(path.dirname(path.resolve(file))).href + '/');
  const out = { meshes: 0, vertices: 0, indices: 0, attributes: [], uvMin: [Infinity, Infinity],
                uvMax: [-Infinity, -Infinity], maps: {}, images: [] };
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    out.meshes += 1;
    const g = o.geometry;
    out.vertices += g.attributes.position.count;
    out.indices += g.index ? g.index.count : 0;
    out.attributes = Object.keys(g.attributes).sort();
    const uv = g.attributes.uv;
    for (let i = 0; uv && i < uv.count; ++i) {
      out.uvMin = [Math.min(out.uvMin[0], uv.getX(i)), Math.min(out.uvMin[1], uv.getY(i))];
      out.uvMax = [Math.max(out.uvMax[0], uv.getX(i)), Math.max(out.uvMax[1], uv.getY(i))];
    }
    for (const slot of ['map', 'aoMap', 'normalMap']) {
      const t = o.material[slot];
      out.maps[slot] = !!t;
      if (t) out.images.push({ slot, ...t.userData.size });
    }
  });
  console.log(JSON.stringify(out));
  process.exit(out.meshes > 0 ? 0 : 1);
} catch (e) {
  console.error(`${file}: ${e.message ?? e}`);
  process.exit(1);
}
