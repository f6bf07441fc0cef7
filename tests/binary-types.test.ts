// Which request paths get a binary content type (src/serve/binary-types.ts); the servers themselves are checked
// in tests/e2e/isolation.e2e.ts.
import { describe, expect, it } from 'vitest';
import { binaryTypeOf } from '../src/serve/binary-types.ts';

describe('binaryTypeOf', () => {
  it('types the databases, recordings and avatars, whatever the query, case or directory', () => {
    expect(binaryTypeOf('/motiondb/basketball.cmdb?first=abc')).toBe('application/octet-stream');
    expect(binaryTypeOf('/rec/session.CMREC')).toBe('application/octet-stream');
    expect(binaryTypeOf('/avatars/Godette_vrm_v4.vrm#x')).toBe('model/gltf-binary');
  });
  it('leaves everything else to the static server', () => {
    for (const u of ['/', '/index.html', '/assets/main.js', '/motiondb/index.json', '/a.cmdb.json', '/cmdb', undefined]) expect(binaryTypeOf(u)).toBeNull();
  });
});
