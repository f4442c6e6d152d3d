// A small static file server for the built web app (build/web/), with the cross-origin isolation headers
// that let the page use SharedArrayBuffer and the threaded WebAssembly build:
//     Cross-Origin-Opener-Policy: same-origin
//     Cross-Origin-Embedder-Policy: require-corp
//
//     node web/server.mjs [--root DIR] [--port N] [--host H] [--no-isolation]
//
// PORT and HOST in the environment are the defaults of --port and --host. --port 0 picks a free port. The
// first stdout line is "Rivulet: serving DIR at http://HOST:PORT/" (scripts read the URL from it).
// --no-isolation leaves the two headers out, as a plain static host would: the page then runs its
// single-threaded build. Only GET and HEAD; no directory listings; paths cannot leave the root.
import { createServer } from 'node:http';
import { createReadStream, statSync } from 'node:fs';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = fileURLToPath(new URL('.', import.meta.url));

/// Content types of the files the app ships.
const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.ico': 'image/x-icon',
  '.csv': 'text/csv; charset=utf-8',
  '.txt': 'text/plain; charset=utf-8',
};

/// Parses the command line into {root, port, host, isolation}.
export function parseArgs(argv, env = process.env) {
  const opts = {
    root: resolve(here, '..', 'build', 'web'),
    port: env.PORT !== undefined && env.PORT !== '' ? Number(env.PORT) : 8080,
    host: env.HOST || '127.0.0.1',
    isolation: true,
  };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--root') opts.root = resolve(value());
    else if (a === '--port') opts.port = Number(value());
    else if (a === '--host') opts.host = value();
    else if (a === '--no-isolation') opts.isolation = false;
    else if (a === '--help' || a === '-h') {
      opts.help = true;
    } else throw new Error(`unknown option "${a}" (valid: --root DIR, --port N, --host H, --no-isolation)`);
  }
  if (!Number.isInteger(opts.port) || opts.port < 0 || opts.port > 65535) {
    throw new Error(`port must be an integer in [0, 65535], got "${opts.port}"`);
  }
  return opts;
}

/// Starts serving; resolves to the http.Server once it listens.
export function serve({ root, port, host, isolation }) {
  const rootDir = resolve(root);
  const server = createServer((req, res) => {
    const headers = { 'Cache-Control': 'no-cache', 'Cross-Origin-Resource-Policy': 'same-origin' };
    if (isolation) {
      headers['Cross-Origin-Opener-Policy'] = 'same-origin';
      headers['Cross-Origin-Embedder-Policy'] = 'require-corp';
    }
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      res.writeHead(405, { ...headers, Allow: 'GET, HEAD' });
      res.end('method not allowed\n');
      return;
    }
    let path;
    try {
      path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    } catch {
      res.writeHead(400, headers);
      res.end('bad request\n');
      return;
    }
    if (path.endsWith('/')) path += 'index.html';
    const file = normalize(join(rootDir, path));
    if (file !== rootDir && !file.startsWith(rootDir + sep)) {
      res.writeHead(403, headers);
      res.end('forbidden\n');
      return;
    }
    let st;
    try {
      st = statSync(file);
    } catch {
      st = null;
    }
    if (!st || !st.isFile()) {
      res.writeHead(404, { ...headers, 'Content-Type': 'text/plain; charset=utf-8' });
      res.end(`not found: ${path}\n`);
      return;
    }
    res.writeHead(200, {
      ...headers,
      'Content-Type': TYPES[extname(file).toLowerCase()] || 'application/octet-stream',
      'Content-Length': st.size,
    });
    if (req.method === 'HEAD') {
      res.end();
      return;
    }
    createReadStream(file).pipe(res);
  });
  return new Promise((resolveListen, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => resolveListen(server));
  });
}

const isMain = process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url);
if (isMain) {
  let opts;
  try {
    opts = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`server: ${e.message}`);
    process.exit(2);
  }
  if (opts.help) {
    console.log('usage: node web/server.mjs [--root DIR] [--port N] [--host H] [--no-isolation]');
    process.exit(0);
  }
  try {
    statSync(join(opts.root, 'index.html'));
  } catch {
    console.error(`server: ${join(opts.root, 'index.html')} not found; build the app first with 'make web'`);
    process.exit(1);
  }
  serve(opts).then(
    (server) => {
      const { port } = server.address();
      const shown = opts.host === '0.0.0.0' ? 'localhost' : opts.host;
      console.log(`Rivulet: serving ${opts.root} at http://${shown}:${port}/` +
                  (opts.isolation ? ' (cross-origin isolated: threads build)' : ' (no COOP/COEP: single-threaded build)'));
    },
    (e) => {
      console.error(`server: cannot listen on ${opts.host}:${opts.port}: ${e.message}`);
      process.exit(1);
    },
  );
}
