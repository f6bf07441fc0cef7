// The console link's pure parts: message checks both ways and the headset's outbox of unacknowledged events.
import { describe, expect, it } from 'vitest';
import { ACK_BATCH, Outbox, parseConsoleMessage, parseHeadsetMessage } from '../src/study/console-link.ts';
import { defaultConfig } from '../src/study/config.ts';
import type { StudyEvent } from '../src/study/log.ts';

const ev = (seq: number): StudyEvent => ({ id: `P1:s:${seq}`, participant: 'P1', session: 's', seq, type: 'answer', step: 2, wall: '2026-12-18T09:00:00.000Z', t: seq, item: 'upper', value: 'A', protocol: 'agency', appVersion: '0.1.0', configHash: 'abcd1234' });

describe('console link', () => {
  it('accepts only well-formed console messages', () => {
    expect(parseConsoleMessage({ kind: 'ack', ids: ['a', 'b'] })).toEqual({ kind: 'ack', ids: ['a', 'b'] });
    expect(parseConsoleMessage({ kind: 'ack', ids: Array(ACK_BATCH + 1).fill('x') })).toBeNull();
    expect(parseConsoleMessage({ kind: 'ack', ids: [1] })).toBeNull();
    expect(parseConsoleMessage({ kind: 'command', action: 'pause' })).toEqual({ kind: 'command', action: 'pause' });
    expect(parseConsoleMessage({ kind: 'command', action: 'delete-everything' })).toBeNull();
    expect(parseConsoleMessage({ kind: 'command', action: 'annotate', note: 'x'.repeat(401) })).toBeNull();
    expect(parseConsoleMessage(null)).toBeNull();
  });
  it('accepts a headset event or hello, rejects an event missing a field or a hello with a bad configuration', () => {
    expect(parseHeadsetMessage({ kind: 'event', event: ev(1) })).toEqual({ kind: 'event', event: ev(1) });
    const { id: _id, ...noId } = ev(1);
    expect(parseHeadsetMessage({ kind: 'event', event: noId })).toBeNull();
    expect(parseHeadsetMessage({ kind: 'event', event: { ...ev(1), type: 'drop-table' } })).toBeNull();
    const hello = { kind: 'hello', participant: 'P1', participantIndex: 0, appVersion: '0.1.0', config: defaultConfig('agency') };
    expect(parseHeadsetMessage(hello)?.kind).toBe('hello');
    expect(parseHeadsetMessage({ ...hello, config: { ...defaultConfig('agency'), version: 7 } })).toBeNull();
  });
  it('the outbox re-sends the unacknowledged, oldest first, a few per tick, never before retryMs', () => {
    const o = new Outbox(1000, 3);
    for (let i = 0; i < 8; i++) o.add(ev(i), 0);
    expect(o.resend(500)).toEqual([]);                     // just sent
    expect(o.resend(1000).map((e) => e.seq)).toEqual([0, 1, 2]);
    expect(o.resend(1001).map((e) => e.seq)).toEqual([3, 4, 5]);
    expect(o.ack(['P1:s:0', 'P1:s:1', 'P1:s:9'])).toBe(2);
    expect(o.size).toBe(6);
    o.due();                                                // a console joined / the relay came back
    expect(o.resend(1002).map((e) => e.seq)).toEqual([2, 3, 4]);
    o.ack([2, 3, 4, 5, 6, 7].map((s) => `P1:s:${s}`));
    expect(o.size).toBe(0);
    expect(o.resend(99999)).toEqual([]);
  });
});
