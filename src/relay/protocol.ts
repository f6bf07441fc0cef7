// What the relay server and its clients agree on (no DOM, no Node: both sides import it). The relay
// carries the pose stream's binary records (src/stream/format.ts) unchanged; its own control messages
// are small JSON text messages. docs/relay.md describes the protocol.

/** The WebSocket endpoint, on the same origin as the page (wss:// under HTTPS). */
export const RELAY_PATH = '/relay';
/** GET: the live rooms, JSON ({ rooms: RoomInfo[] }). */
export const ROOMS_PATH = '/relay/rooms';
/** POST (only when the server was started with test hooks): drop every connection and room, refuse for `downMs`. */
export const TEST_RESTART_PATH = '/relay/_test/restart';

/** Room codes: 4 characters without look-alikes (no 0/O, 1/I/L), 32⁴ ≈ 1 M codes. */
export const CODE_ALPHABET = 'ABCDEFGHJKMNPQRSTUVWXYZ23456789';
export const CODE_LENGTH = 4;
export const CODE_PATTERN = new RegExp(`^[${CODE_ALPHABET}]{${CODE_LENGTH}}$`);

export function normaliseCode(s: string | null | undefined): string | null {
  const c = (s ?? '').trim().toUpperCase();
  return CODE_PATTERN.test(c) ? c : null;
}

/** The WebSocket close codes the relay uses (4000–4999 are the application's). */
export const CloseCode = {
  NoSuchRoom: 4404,
  RoomFull: 4429,
  RoomExpired: 4410,
  TooManyRooms: 4503,
  BadRequest: 4400,
  /** The relay is restarting (or was told to drop everyone): reconnect. */
  Restart: 4012,
} as const;

export interface RoomInfo {
  code: string;
  /** Is the sender (the headset) connected now? */
  live: boolean;
  spectators: number;
  /** The activity the sender last reported (its last database event), if any. */
  activity: string | null;
  /** Frames per second the sender delivered over the last second. */
  fps: number;
  ageSeconds: number;
}

/** Relay → client control messages. */
export type RelayToClient =
  | { type: 'welcome'; role: 'sender' | 'spectator'; room: string; token?: string; live: boolean; spectators: number }
  | { type: 'peers'; spectators: number; live: boolean }
  | { type: 'pong'; t: number; server: number }
  | { type: 'error'; code: string; message: string }
  /** A spectator's message for the sender (the study console's acknowledgements and commands), forwarded as it is. */
  | { type: 'console'; body: Record<string, unknown> };

/** Client → relay control messages. */
export type ClientToRelay =
  | { type: 'ping'; t: number }
  /** Spectator → the room's sender: a small JSON object (≤ maxControlBytes in all), rate-limited like records. */
  | { type: 'console'; body: Record<string, unknown> };
