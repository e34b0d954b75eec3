// Filters the catalogue index by id and title; no server needed (the index is a script).
(function () {
  "use strict";
  var input = document.getElementById("search");
  var results = document.getElementById("results");
  var entries = window.APO_INDEX || [];
  function show(query) {
    results.textContent = "";
    var words = query.toLowerCase().split(/\s+/).filter(Boolean);
    if (!words.length) { return; }
    entries.filter(function (e) {
      var text = (e.id + " " + e.title + " " + e.kind).toLowerCase();
      return words.every(function (w) { return text.indexOf(w) >= 0; });
    }).slice(0, 50).forEach(function (e) {
      var item = document.createElement("li");
      var link = document.createElement("a");
      link.href = e.href;
      link.textContent = e.id;
      item.appendChild(link);
      item.appendChild(document.createTextNode(" " + e.title + " (" + e.kind + ")"));
      results.appendChild(item);
    });
    if (!results.firstChild) {
      var none = document.createElement("li");
      none.textContent = "No entry matches.";
      results.appendChild(none);
    }
  }
  input.addEventListener("input", function () { show(input.value); });
}());
