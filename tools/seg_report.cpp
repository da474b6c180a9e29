#include "tools/seg_report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace mpca::tools {

std::vector<uint8_t> PartsJson(const Animation& a, const enc::Segmentation& seg, int up) {
  const uint32_t n = a.vertex_count, m = a.frame_count, parts = seg.part_count;
  std::vector<char> border(n, 0);
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = a.triangles[t + size_t(k)], v = a.triangles[t + size_t((k + 1) % 3)];
      if (seg.part_of_vertex[u] != seg.part_of_vertex[v]) border[u] = border[v] = 1;
    }
  std::vector<std::vector<uint32_t>> vertices(parts), borders(parts);
  for (uint32_t v = 0; v < n; ++v) {
    vertices[seg.part_of_vertex[v]].push_back(v);
    if (border[v]) borders[seg.part_of_vertex[v]].push_back(v);
  }
  nlohmann::json j;
  j["vertex_count"] = n;
  j["frame_count"] = m;
  j["up"] = std::string(1, "xyz"[up]);
  j["part_count"] = parts;
  j["parts"] = nlohmann::json::array();
  const float* rest = a.Frame(0);
  for (uint32_t p = 0; p < parts; ++p) {
    double sum_c = 0, max_c = 0, sum_d2 = 0, max_d = 0;
    for (uint32_t v : vertices[p]) {
      const double c = v < seg.complexity.size() ? seg.complexity[v] : 0;
      sum_c += c;
      max_c = std::max(max_c, c);
      for (uint32_t f = 0; f < m; ++f) {
        const float* q = a.Frame(f);
        double d2 = 0;
        for (int c3 = 0; c3 < 3; ++c3) {
          const double d = double(q[3 * v + uint32_t(c3)]) - rest[3 * v + uint32_t(c3)];
          d2 += d * d;
        }
        sum_d2 += d2;
        max_d = std::max(max_d, std::sqrt(d2));
      }
    }
    const double count = double(std::max<size_t>(vertices[p].size(), 1));
    j["parts"].push_back({{"id", p},
                          {"vertices", vertices[p]},
                          {"border_vertices", borders[p]},
                          {"motion",
                           {{"mean_complexity", sum_c / count},
                            {"max_complexity", max_c},
                            {"rms_displacement", std::sqrt(sum_d2 / (count * std::max<uint32_t>(m, 1)))},
                            {"max_displacement", max_d}}}});
  }
  const std::string text = j.dump(1) + "\n";
  return std::vector<uint8_t>(text.begin(), text.end());
}

std::vector<uint8_t> IndexHtml(const std::string& input, uint32_t part_count, char up) {
  std::string name = input;
  for (const char* bad : {"&", "<", ">", "\""}) {
    for (size_t at; (at = name.find(bad)) != std::string::npos;) name.replace(at, 1, "_");
  }
  const std::string up_vector = up == 'x' ? "1, 0, 0" : up == 'z' ? "0, 0, 1" : "0, 1, 0";
  std::string html = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>mpca-seg: )" + name + R"(</title>
<style>body{font-family:sans-serif;margin:1em}img{max-width:32%;border:1px solid #ccc}#view{width:100%;height:60vh;border:1px solid #ccc}</style>
<script type="importmap">{"imports":{"three":"https://unpkg.com/three@0.170.0/build/three.module.js","three/addons/":"https://unpkg.com/three@0.170.0/examples/jsm/"}}</script>
</head><body>
<h1>)" + name + " &mdash; " + std::to_string(part_count) + R"( parts (up: +)" + std::string(1, up) + R"()</h1>
<p><img src="parts-front.png" alt="front"> <img src="parts-side.png" alt="side"> <img src="parts-three-quarter.png" alt="three-quarter"></p>
<p><img src="frames.png" alt="six frames across the clip" style="max-width:100%"></p>
<p><img src="complexity.png" alt="motion complexity"> <img src="similarity.png" alt="motion similarity"></p>
<div id="view"></div>
<p>parts.glb (vertex groups in the <code>_PART</code> attribute), parts.json (vertices, borders, motion), parts.txt, parts.ply.</p>
<script type="module">
import * as THREE from 'three';
import {GLTFLoader} from 'three/addons/loaders/GLTFLoader.js';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';
const box = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({antialias: true});
renderer.setSize(box.clientWidth, box.clientHeight);
box.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 3));
const camera = new THREE.PerspectiveCamera(40, box.clientWidth / box.clientHeight, 0.001, 1e6);
camera.up.set()" + up_vector + R"();
const controls = new OrbitControls(camera, renderer.domElement);
new GLTFLoader().load('parts.glb', (gltf) => {
  scene.add(gltf.scene);
  const bounds = new THREE.Box3().setFromObject(gltf.scene);
  const centre = bounds.getCenter(new THREE.Vector3()), size = bounds.getSize(new THREE.Vector3()).length();
  controls.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(0.9, 0.6, 1.2).multiplyScalar(size));
  camera.lookAt(centre);
});
renderer.setAnimationLoop(() => { controls.update(); renderer.render(scene, camera); });
</script>
</body></html>
)";
  return std::vector<uint8_t>(html.begin(), html.end());
}

}  // namespace mpca::tools
