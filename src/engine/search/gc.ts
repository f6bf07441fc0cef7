// A handle on V8's garbage collector for the allocation checks in the tests and the benchmark (not used by
// the engine at run time). `--expose-gc` can be switched on from inside a running process: the flag takes
// effect for contexts created afterwards, so `gc` is fetched from a fresh vm context.
// Node-only; imported lazily so the engine stays free of Node modules in the browser build.
export async function loadGc(): Promise<(() => void) | null> {
  const g = (globalThis as { gc?: () => void }).gc;
  if (typeof g === 'function') return g;
  try {
    const v8 = await import('node:v8');
    const vm = await import('node:vm');
    v8.setFlagsFromString('--expose-gc');
    const fn = vm.runInNewContext('gc') as unknown;
    return typeof fn === 'function' ? (fn as () => void) : null;
  } catch {
    return null;
  }
}
