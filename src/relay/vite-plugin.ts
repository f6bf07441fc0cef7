// Mounts the relay (server.ts) on the server Vite already runs: the dev server (`npm start`, and
// `npm run serve:quest`, whose HTTPS server it then is) and the preview server (`vite preview`,
// `serve:quest --build`, the e2e suite). One process serves the page and the relay, same origin.
import type { Connect, Plugin } from 'vite';
import type { Server as HttpServer } from 'node:http';
import { Relay, type RelayOptions } from './server.ts';

export function relayPlugin(opts: RelayOptions = {}): Plugin {
  const mount = (httpServer: HttpServer | null, middlewares: Connect.Server): void => {
    if (!httpServer) return; // middleware mode: whoever owns the server mounts the relay
    const relay = new Relay({ testHooks: process.env.COOLMOVES_RELAY_TEST_HOOKS === '1', ...opts });
    httpServer.on('upgrade', (req, socket, head) => { relay.handleUpgrade(req, socket, head); });
    httpServer.on('close', () => relay.close());
    middlewares.use(relay.handleHttp);
  };
  return {
    name: 'coolmoves-relay',
    configureServer(server) { mount(server.httpServer as HttpServer | null, server.middlewares); },
    configurePreviewServer(server) { mount(server.httpServer as HttpServer, server.middlewares); },
  };
}
