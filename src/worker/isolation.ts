// Whether this page may share memory with the engine Worker. The servers send COOP same-origin + COEP
// credentialless (vite.config.ts), so in a browser that supports both `crossOriginIsolated` is true and SharedArrayBuffer exists; elsewhere (Safari, a
// plain static server without the headers, file://) the engine falls back to postMessage. What a user is
// told when a cross-origin load fails under isolation is the loader's (src/app/bodies/vrm-load.ts fetchVrm).

/** True when SharedArrayBuffer can be created and shared with a Worker here. */
export function canShareMemory(scope: { crossOriginIsolated?: boolean; SharedArrayBuffer?: unknown } = globalThis as never): boolean {
  return scope.crossOriginIsolated === true && typeof scope.SharedArrayBuffer === 'function';
}
