// Content types for the app's binary files, on every server that reads vite.config.ts (`npm start`,
// `npm run serve:quest` in both modes, `vite preview`, the e2e and browser-benchmark servers).
//
// Why: the static file server knows no type for `.cmdb` (motion databases), `.cmrec` (recordings) or `.vrm`
// (avatars) and sends an empty Content-Type, which `vite preview`'s compression middleware reads as text/plain
// and so gzips on every request. For the 3.2 MB basketball database that took 145–175 ms on this machine
// against 13–28 ms uncompressed (curl with and without Accept-Encoding, 2026-12-18), to save 17 % of the bytes:
// the first accentuated pose waited mostly on it (docs/performance.md). With a binary type set before the
// static server runs (it keeps a type already on the response), nothing compresses these files on the fly.
import type { Plugin } from 'vite';
import type { IncomingMessage, ServerResponse } from 'node:http';

/** Extension → the type sent for it. VRM is glTF binary (GLB) with VRM extensions. */
export const BINARY_TYPES: Readonly<Record<string, string>> = {
  '.cmdb': 'application/octet-stream',
  '.cmrec': 'application/octet-stream',
  '.vrm': 'model/gltf-binary',
};

/** The type for a request path (query and fragment ignored), or null when it is not one of BINARY_TYPES. */
export function binaryTypeOf(url: string | undefined): string | null {
  if (!url) return null;
  const path = url.split(/[?#]/, 1)[0].toLowerCase();
  const dot = path.lastIndexOf('.');
  return dot >= 0 ? BINARY_TYPES[path.slice(dot)] ?? null : null;
}

function setBinaryType(req: IncomingMessage, res: ServerResponse, next: () => void): void {
  const type = binaryTypeOf(req.url);
  if (type) res.setHeader('Content-Type', type);
  next();
}

export function binaryTypesPlugin(): Plugin {
  return {
    name: 'coolmoves-binary-types',
    // Added before Vite's own middlewares (no function returned), so the type is on the response before the
    // static server and the compression middleware look at it.
    configureServer(server) { server.middlewares.use(setBinaryType); },
    configurePreviewServer(server) { server.middlewares.use(setBinaryType); },
  };
}
