// The offline cache of the built page. vite.config.ts (plugin `railopt-offline`)
// copies this file to dist/sw.js with the two placeholders below replaced: ASSETS by the list of
// every file of the build (index.html, the hashed JS, CSS, worker and .wasm), the cache name by
// one with a hash of those files, so each build has its own cache and a new build replaces the old.
//
// install: cache every asset (bypassing the HTTP cache), then take over at once;
// activate: delete the caches of other builds, control the open pages;
// fetch: same-origin GET requests cache-first (ignoring the query string; a page navigation is
// answered with the cached index.html), else the network — and what the network gives is cached
// too, so a file the list missed is still there offline after its first use.
//
// A new build is picked up the way browsers update service workers: the next visit fetches
// sw.js, finds it changed, installs the new cache and activates it; the visit after that shows
// the new build.

const ASSETS = __RAILOPT_ASSETS__;
const CACHE = `railopt-${__RAILOPT_VERSION__}`;

self.addEventListener('install', (event) => {
  event.waitUntil(
    caches
      .open(CACHE)
      .then((cache) => cache.addAll(ASSETS.map((url) => new Request(url, { cache: 'reload' }))))
      .then(() => self.skipWaiting()),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((keys) => Promise.all(keys.filter((key) => key.startsWith('railopt-') && key !== CACHE).map((key) => caches.delete(key))))
      .then(() => self.clients.claim()),
  );
});

async function respond(request) {
  const cache = await caches.open(CACHE);
  const hit = await cache.match(request, { ignoreSearch: true });
  if (hit) return hit;
  if (request.mode === 'navigate') {
    const page = await cache.match(new URL('./index.html', self.registration.scope).href);
    if (page) return page;
  }
  const response = await fetch(request);
  if (response.ok && response.type === 'basic') await cache.put(request, response.clone());
  return response;
}

self.addEventListener('fetch', (event) => {
  const { request } = event;
  if (request.method !== 'GET' || new URL(request.url).origin !== self.location.origin) return;
  event.respondWith(respond(request));
});
