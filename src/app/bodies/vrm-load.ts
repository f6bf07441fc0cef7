// Loading a VRM avatar: the bytes (the shipped sample, a user's file, ?vrm=URL, or the last one kept in
// IndexedDB), parsed by three.js' GLTFLoader with @pixiv/three-vrm's plugin. Every way a file can be wrong
// ends in a VrmLoadError whose message says what to do; the caller keeps the previous avatar.
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils, type VRM } from '@pixiv/three-vrm';
import { openDB, type DBSchema } from 'idb';

export type VrmErrorCode = 'fetch' | 'cross-origin' | 'not-gltf' | 'parse' | 'no-humanoid';

export class VrmLoadError extends Error {
  constructor(readonly code: VrmErrorCode, message: string) { super(message); this.name = 'VrmLoadError'; }
}

/** The shipped sample (CC BY 3.0, credited in the app and the README) and its credit line. */
export const SAMPLE_VRM = {
  file: 'avatars/Godette_vrm_v4.vrm',
  name: 'Low-Poly Godette',
  credit: '“Low-Poly Godette” by SirRichard94 (github.com/SirRichard94/low-poly-godette), VRM adaptation by Lyuma (V-Sekai/godot-vrm), CC BY 3.0',
  creditUrl: 'https://github.com/SirRichard94/low-poly-godette',
} as const;

/**
 * Fetches a VRM by URL. A cross-origin URL needs the server's permission (CORS: Access-Control-Allow-Origin);
 * the page is cross-origin isolated (COEP credentialless), so the request is made without credentials and
 * a server that does not answer with CORS headers is refused by the browser — the message says so.
 */
export async function fetchVrm(url: string): Promise<ArrayBuffer> {
  let res: Response;
  const cross = new URL(url, location.href).origin !== location.origin;
  try {
    res = await fetch(url, { mode: 'cors', credentials: 'omit' });
  } catch (e) {
    throw new VrmLoadError(cross ? 'cross-origin' : 'fetch', cross
      ? `Could not load ${url}: the server did not allow a cross-origin request (it must send Access-Control-Allow-Origin; this page is cross-origin isolated) or it is unreachable. Download the file and drop it on the page instead.`
      : `Could not load ${url}: ${(e as Error).message}`);
  }
  if (!res.ok) throw new VrmLoadError('fetch', `Could not load ${url}: HTTP ${res.status}`);
  return res.arrayBuffer();
}

/**
 * Parses VRM bytes (VRM 0.x or 1.0). Throws a VrmLoadError for a file that is not glTF, a glTF that does not
 * parse, or a glTF without a VRM humanoid.
 */
export async function parseVrm(bytes: ArrayBuffer, label: string): Promise<VRM> {
  const head = new Uint8Array(bytes, 0, Math.min(4, bytes.byteLength));
  const magic = String.fromCharCode(...head);
  if (magic !== 'glTF' && !looksLikeJson(bytes)) {
    throw new VrmLoadError('not-gltf', `${label} is not a VRM: it is not a glTF file (a .vrm starts with “glTF”).`);
  }
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  let gltf;
  try {
    gltf = await loader.parseAsync(bytes, '');
  } catch (e) {
    const msg = (e as Error).message ?? String(e);
    if (/required human bone|humanoid/i.test(msg)) {
      throw new VrmLoadError('no-humanoid', `${label} has a VRM humanoid that lacks required bones (${msg}).`);
    }
    throw new VrmLoadError('parse', `${label} could not be read as a VRM: ${msg}`);
  }
  const vrm = gltf.userData.vrm as VRM | undefined;
  if (!vrm || !vrm.humanoid) {
    throw new VrmLoadError('no-humanoid', `${label} is a glTF model without a VRM humanoid (no VRM / VRMC_vrm extension), so it cannot be driven as an avatar. Export it as VRM (e.g. with the VRM add-on for Blender).`);
  }
  // Fewer skinning updates: one skeleton for all meshes, and no vertices that no bone moves.
  VRMUtils.removeUnnecessaryVertices(gltf.scene);
  VRMUtils.combineSkeletons(gltf.scene);
  return vrm;
}

function looksLikeJson(bytes: ArrayBuffer): boolean {
  const b = new Uint8Array(bytes, 0, Math.min(64, bytes.byteLength));
  for (const c of b) { if (c === 0x7b) return true; if (c > 0x20) return false; }
  return false;
}

// ---- the last user VRM, kept for the next visit ----

interface AvatarSchema extends DBSchema {
  vrm: { key: string; value: { name: string; bytes: ArrayBuffer; savedAt: number } };
}
const DB_NAME = 'coolmoves-avatars';

async function store() {
  return openDB<AvatarSchema>(DB_NAME, 1, { upgrade(db) { db.createObjectStore('vrm'); } });
}

/** Keeps a user's VRM (bytes and file name) as "the last one"; failures only lose the convenience. */
export async function saveLastVrm(name: string, bytes: ArrayBuffer): Promise<void> {
  const db = await store();
  await db.put('vrm', { name, bytes, savedAt: Date.now() }, 'last');
  db.close();
}

export async function loadLastVrm(): Promise<{ name: string; bytes: ArrayBuffer } | null> {
  const db = await store();
  const v = await db.get('vrm', 'last');
  db.close();
  return v ? { name: v.name, bytes: v.bytes } : null;
}

export async function forgetLastVrm(): Promise<void> {
  const db = await store();
  await db.delete('vrm', 'last');
  db.close();
}
