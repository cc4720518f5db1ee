// _lancer: the compiled half of the Python package. lancer/__init__.py wraps it.
//
// Scene.render releases the GIL and renders on a worker thread while the calling
// thread polls: every 50 ms it takes the GIL back to call the progress callback and
// to check for signals, so Ctrl-C (KeyboardInterrupt) cancels the render cleanly.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <variant>

#include "core/bench/accuracy.h"
#include "core/error.h"
#include "core/image/image_io.h"
#include "core/loader/animation.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/asset_cache.h"
#include "core/plugin/memory_budget.h"
#include "core/render/output.h"
#include "core/render/renderer.h"
#include "core/render/report.h"

namespace py = pybind11;
using namespace lancer;

namespace {

struct PyScene {
  std::shared_ptr<RenderScene> scene;
  std::shared_ptr<RenderResult> last;
};

py::dict renderScene(PyScene& self, int spp, int threads, py::object progress) {
  // lancer/__init__.py checks first with Python's types; this guards _lancer itself.
  if (spp < 0) throw Error("render: spp: expected a positive integer, got " + std::to_string(spp));
  resolveThreadCount(threads);  // an Error beyond kMaxThreads or below 0
  RenderControl control;
  RenderOptions options{spp, threads};
  std::exception_ptr failure;
  std::unique_ptr<RenderResult> result;
  std::atomic<bool> finished{false};
  std::shared_ptr<RenderScene> scene = self.scene;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        result = std::make_unique<RenderResult>(render(*scene, options, control));
      } catch (...) {
        failure = std::current_exception();
      }
      finished = true;
    });
    try {
      while (!finished) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!progress.is_none())
          progress(double(control.pixelsDone) / std::max<int64_t>(1, control.pixelsTotal));
      }
    } catch (...) {
      control.cancel = true;
      worker.join();
      throw;
    }
    worker.join();
  }
  if (failure) std::rethrow_exception(failure);
  if (!progress.is_none()) progress(1.0);
  self.last = std::shared_ptr<RenderResult>(std::move(result));

  ImageChannels image = filmImage(*scene, *self.last);
  size_t nc = image.channelNames.size();
  auto channels = [&](std::initializer_list<const char*> names) {
    std::vector<size_t> index;
    for (const char* n : names)
      for (size_t c = 0; c < nc; ++c)
        if (image.channelNames[c] == n) index.push_back(c);
    std::vector<py::ssize_t> shape{image.height, image.width};
    if (index.size() > 1) shape.push_back(py::ssize_t(index.size()));
    py::array_t<float> out(shape);
    float* dst = out.mutable_data();
    size_t pixels = size_t(image.width) * image.height;
    for (size_t p = 0; p < pixels; ++p)
      for (size_t k = 0; k < index.size(); ++k) dst[p * index.size() + k] = image.pixels[p * nc + index[k]];
    return out;
  };
  py::dict out;
  out["rgb"] = channels({"R", "G", "B"});
  out["alpha"] = channels({"A"});
  for (const std::string& aov : scene->film.aovs) {
    if (aov == "albedo") out["albedo"] = channels({"albedo.R", "albedo.G", "albedo.B"});
    if (aov == "normal") out["normal"] = channels({"N.X", "N.Y", "N.Z"});
    if (aov == "depth") out["depth"] = channels({"Z"});
    if (aov == "variance") out["variance"] = channels({"variance.R", "variance.G", "variance.B"});
  }
  out["report"] = renderReport(*scene, *self.last).dump();
  return out;
}

}  // namespace

PYBIND11_MODULE(_lancer, m) {
  m.doc() = "lancer's compiled core";
  m.attr("__version__") = LANCER_VERSION;
  py::register_exception<Error>(m, "LancerError", PyExc_ValueError);

  py::class_<PyScene>(m, "Scene")
      .def("render", &renderScene, py::arg("spp") = 0, py::arg("threads") = 0,
           py::arg("progress") = py::none())
      .def("info", [](const PyScene& s) { return sceneReport(*s.scene).dump(); })
      .def(
          "write",
          [](const PyScene& s, const std::string& image, const std::string& preview) {
            if (!s.last) throw Error("write: nothing rendered yet");
            // Writing a large EXR takes a while: other Python threads run meanwhile (and may
            // write the same path: the temporaries are unique, the last rename wins).
            std::shared_ptr<RenderScene> scene = s.scene;
            std::shared_ptr<RenderResult> last = s.last;
            py::gil_scoped_release release;
            writeOutputs(*scene, *last, OutputPaths{image, preview, ""});
          },
          py::arg("path"), py::arg("preview") = "")
      .def_property_readonly("width", [](const PyScene& s) { return s.scene->film.width; })
      .def_property_readonly("height", [](const PyScene& s) { return s.scene->film.height; })
      .def_property_readonly("name", [](const PyScene& s) { return s.scene->name; })
      // Every file the scene read (meshes, textures, grids...), absolute: what a batch's
      // manifest checks before it skips a finished frame.
      .def_property_readonly("input_files", [](const PyScene& s) {
        std::vector<std::string> files;
        for (const auto& f : s.scene->inputFiles) files.push_back(std::filesystem::absolute(f).string());
        return files;
      });

  m.attr("max_threads") = kMaxThreads;
  m.def("parse_memory_size", &parseMemorySize, py::arg("text"));
  m.def("default_memory_limit", &defaultMemoryLimit);
  m.def(
      "load_file",
      [](const std::string& path, const std::vector<std::string>& overrides, uint64_t maxMemory) {
        return PyScene{std::shared_ptr<RenderScene>(loadSceneFile(path, overrides, maxMemory)), nullptr};
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{}, py::arg("max_memory") = 0);
  m.def(
      "load_json",
      [](const std::string& text, const std::string& name, const std::string& baseDir,
         const std::vector<std::string>& overrides, uint64_t maxMemory) {
        return PyScene{std::shared_ptr<RenderScene>(
                           loadSceneText(text, name, baseDir, overrides, maxMemory, JsonLines::Unnamed)),
                       nullptr};
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"),
      py::arg("overrides") = std::vector<std::string>{}, py::arg("max_memory") = 0);
  m.def(
      "bench_accuracy",
      [](const std::string& path, const std::vector<std::string>& integrators, const std::vector<int>& spp,
         const std::vector<int>& maxDepth, const std::vector<double>& minContribution, int referenceSpp,
         int referenceMaxDepth, double scale, int threads, const std::string& outDir,
         const std::vector<std::string>& overrides, py::object log) {
        AccuracySweep sweep;
        sweep.integrators = integrators;
        sweep.spp = spp;
        sweep.maxDepth = maxDepth;
        sweep.minContribution = minContribution;
        sweep.referenceSpp = referenceSpp;
        sweep.referenceMaxDepth = referenceMaxDepth;
        sweep.scale = scale;
        sweep.threads = threads;
        sweep.outDir = outDir;
        sweep.overrides = overrides;
        AccuracyResult r;
        {
          py::gil_scoped_release release;
          r = runAccuracySweep(path, sweep, [&](const std::string& line) {
            py::gil_scoped_acquire acquire;
            if (!log.is_none()) log(line);
          });
        }
        py::list rows;
        for (const AccuracyRow& row : r.rows) {
          py::dict d;
          d["integrator"] = row.integrator;
          d["spp"] = row.spp;
          d["max_depth"] = row.maxDepth;
          d["min_contribution"] = row.minContribution;
          d["seconds"] = row.seconds;
          d["rmse"] = row.rmse;
          d["relative_rmse"] = row.relativeRmse;
          d["rmse_over_mean"] = row.rmseOverMean;
          d["mean_bias"] = row.meanBias;
          d["rays"] = row.rays;
          d["pareto"] = row.pareto;
          rows.append(d);
        }
        py::dict out;
        out["rows"] = rows;
        out["csv"] = r.csvPath;
        out["markdown"] = r.markdownPath;
        out["plot"] = r.plotPath;
        out["reference"] = r.referencePath;
        out["reference_cached"] = r.referenceCached;
        out["reference_noise"] = r.referenceNoise;
        out["width"] = r.width;
        out["height"] = r.height;
        return out;
      },
      py::arg("path"), py::arg("integrators"), py::arg("spp"), py::arg("max_depth"),
      py::arg("min_contribution"), py::arg("reference_spp"), py::arg("reference_max_depth"), py::arg("scale"),
      py::arg("threads"), py::arg("out_dir"), py::arg("overrides"), py::arg("log") = py::none());
  m.def(
      "read_image",
      [](const std::string& path) {
        ImageChannels image = readImage(path);
        size_t nc = image.channelNames.size();
        py::array_t<float> out(std::vector<py::ssize_t>{image.height, image.width, py::ssize_t(nc)});
        std::copy(image.pixels.begin(), image.pixels.end(), out.mutable_data());
        return py::make_tuple(out, image.channelNames);
      },
      py::arg("path"));
  // Every channel and the scalar metadata, for merging the tiles of a batch render.
  m.def(
      "read_exr",
      [](const std::string& path) {
        ImageChannels image = readImage(path);
        py::array_t<float> out(
            std::vector<py::ssize_t>{image.height, image.width, py::ssize_t(image.channelNames.size())});
        std::copy(image.pixels.begin(), image.pixels.end(), out.mutable_data());
        py::dict attributes;
        for (const ImageAttribute& a : image.attributes)
          std::visit([&](const auto& v) { attributes[py::str(a.name)] = v; }, a.value);
        return py::make_tuple(out, image.channelNames, attributes);
      },
      py::arg("path"));
  m.def(
      "write_exr",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> array,
         const std::vector<std::string>& names, const py::dict& attributes, const std::string& path) {
        if (array.ndim() != 3 || size_t(array.shape(2)) != names.size())
          throw Error(path + ": expected an H x W x C float array with C channel names");
        ImageChannels image;
        image.width = int(array.shape(1));
        image.height = int(array.shape(0));
        image.channelNames = names;
        image.pixels.assign(array.data(), array.data() + array.size());
        for (const auto& [key, value] : attributes) {
          std::string name = py::cast<std::string>(key);
          if (py::isinstance<py::bool_>(value) || py::isinstance<py::int_>(value))
            image.attributes.push_back({name, py::cast<int>(value)});
          else if (py::isinstance<py::float_>(value))
            image.attributes.push_back({name, py::cast<float>(value)});
          else
            image.attributes.push_back({name, py::cast<std::string>(py::str(value))});
        }
        py::gil_scoped_release release;
        writeExr(image, path);  // atomic: a temporary, then a rename
      },
      py::arg("array"), py::arg("names"), py::arg("attributes"), py::arg("path"));
  // Files read and reused by the process's asset cache, per kind (core/plugin/asset_cache.h).
  m.def("asset_counts", [] {
    py::dict out;
    for (const auto& [kind, c] : AssetCache::global().counts())
      out[py::str(kind)] = py::dict(py::arg("loads") = c.loads, py::arg("reuses") = c.reuses);
    return out;
  });
  m.def("clear_asset_cache", [] { AssetCache::global().clear(); });
  // The animation's frame range of scene JSON text after --set overrides (core/loader/animation.h).
  m.def(
      "animation_frames",
      [](const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
        Json json = parseJsonText(text, name);
        for (const std::string& o : overrides) applyOverride(json, o);
        FrameRange r = animationFrames(json, name);
        return py::make_tuple(r.first, r.last);
      },
      py::arg("text"), py::arg("name"), py::arg("overrides") = std::vector<std::string>{});
  m.def(
      "write_image",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> array, const std::string& path) {
        if (array.ndim() != 3 || array.shape(2) != 3)
          throw Error(path + ": expected an H x W x 3 float array");
        writeRgbImage(array.data(), int(array.shape(1)), int(array.shape(0)), path);
      },
      py::arg("array"), py::arg("path"));
}
