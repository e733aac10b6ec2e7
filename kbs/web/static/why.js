// The "why" page: the fact trace of an answer (GET /api/why with this page's query).
(function () {
  const params = new URLSearchParams(location.search);
  const back = params.get('back');
  if (back && back.startsWith('/buildings/')) document.getElementById('back').href = back;
  params.delete('back');
  const out = document.getElementById('why');
  fetch('/api/why?' + params.toString()).then(async r => {
    const body = await r.json();
    if (!r.ok) { out.textContent = body.error; out.classList.add('error'); return; }
    document.getElementById('heading').textContent = body.heading;
    document.getElementById('what').textContent =
      body.what === 'route' ? 'Why this route' : 'Why ' + body.what;
    const ol = document.getElementById('steps');
    body.steps.forEach(t => { const li = document.createElement('li'); li.textContent = t; ol.append(li); });
    out.textContent = body.text;
  });
})();
