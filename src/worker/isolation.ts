// Whether this page may share memory with the engine Worker, and what to tell a user whose cross-origin
// load failed. The servers send COOP same-origin + COEP credentialless (vite.config.ts), so in a browser
// that supports both `crossOriginIsolated` is true and SharedArrayBuffer exists; elsewhere (Safari, a
// plain static server without the headers, file://) the engine falls back to postMessage.

/** True when SharedArrayBuffer can be created and shared with a Worker here. */
export function canShareMemory(scope: { crossOriginIsolated?: boolean; SharedArrayBuffer?: unknown } = globalThis as never): boolean {
  return scope.crossOriginIsolated === true && typeof scope.SharedArrayBuffer === 'function';
}

/**
 * A message for a cross-origin fetch that failed before any response (a TypeError from fetch()): under
 * COEP credentialless, CORS requests work exactly as without isolation, so the cause is almost always the
 * other server not allowing this origin to read it (no Access-Control-Allow-Origin), or the server being
 * unreachable; the browser does not say which.
 */
export function describeCrossOriginFailure(url: string, pageOrigin: string, error: unknown): string {
  const why = (error as Error)?.message ?? String(error);
  let origin: string;
  try { origin = new URL(url, pageOrigin).origin; } catch { return `${url} is not a valid URL (${why})`; }
  if (origin === pageOrigin) return `could not load ${url}: ${why}`;
  return `could not load ${url} (${why}). It is on another origin (${origin}): that server must send ` +
    `"Access-Control-Allow-Origin: *" (or ${pageOrigin}) for this page to read it, and must be reachable. ` +
    'Host the file on a server that allows CORS, or put it in public/ and load it from this origin.';
}
