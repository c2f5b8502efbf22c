#include "recorded_procedure.hpp"

#include <map>

#include "gyrocal/api/sha256.hpp"

namespace gyrocal::daemon {

namespace {

// A file's name in the record: its path relative to the top file's folder, so the same files
// have the same names whether the procedures folder was given relative or absolute, or moved.
std::string name_in_record(const std::string& path, const std::filesystem::path& folder) {
    const auto p = std::filesystem::absolute(path).lexically_normal();
    return p.lexically_relative(folder).generic_string();
}

std::filesystem::path folder_of(const std::filesystem::path& top) {
    return std::filesystem::absolute(top).lexically_normal().parent_path();
}

}  // namespace

std::vector<journal::ProcedureFile> recorded_files(const engine::CompileResult& compiled,
                                                   const std::filesystem::path& top) {
    const auto folder = folder_of(top);
    std::vector<journal::ProcedureFile> out;
    out.reserve(compiled.sources.size());
    for (const auto& [path, text] : compiled.sources) {
        out.push_back({name_in_record(path, folder), sha256_hex(text), text});
    }
    return out;
}

std::string compiled_text(const engine::CompileResult& compiled) {
    std::string text;
    for (const auto& f : compiled.plan.files) {
        for (const auto& [path, source] : compiled.sources) {
            if (path == f) {
                text += source;
                break;
            }
        }
    }
    return text;
}

Result<engine::Plan> compile_recorded(const journal::SessionRecord& r,
                                      const std::vector<journal::ProcedureFile>& files,
                                      const engine::StationLimits& limits) {
    if (files.empty()) {
        // Started before issue 30: the journal holds the text but not where each file ends.
        engine::CompileResult compiled = engine::compile_procedure(r.procedure_file, limits);
        if (!compiled.ok()) {
            return make_error(Errc::invalid_state, "procedure " + r.procedure_file + ": " +
                                                       compiled.errors.front().describe());
        }
        if (sha256_hex(compiled_text(compiled)) != r.procedure_sha256) {
            return make_error(Errc::invalid_state,
                              "the procedure files of " + r.procedure_file +
                                  " changed since the session ran, and the session predates the "
                                  "journal's copy of each file: restore them (the certificate "
                                  "records their SHA-256)");
        }
        return std::move(compiled.plan);
    }
    std::map<std::string, const journal::ProcedureFile*> by_name;
    for (const auto& f : files) {
        if (sha256_hex(f.text) != f.sha256) {
            return make_error(Errc::invalid_state, "the journal's copy of procedure file " +
                                                       f.name + " is not the text its SHA-256 (" +
                                                       f.sha256 + ") was taken over");
        }
        by_name.emplace(f.name, &f);
    }
    const auto folder = folder_of(r.procedure_file);
    const engine::SourceReader read = [&](const std::string& path) -> std::optional<std::string> {
        const auto it = by_name.find(name_in_record(path, folder));
        if (it == by_name.end()) {
            return std::nullopt;
        }
        return it->second->text;
    };
    engine::CompileResult compiled = engine::compile_procedure(r.procedure_file, limits, read);
    if (!compiled.ok()) {
        return make_error(Errc::invalid_state,
                          "procedure " + r.procedure_file +
                              " as the journal recorded it: " + compiled.errors.front().describe());
    }
    // The texts compiled are the chained snapshot, byte for byte: the files' table is not in
    // the chain itself, this binds it to what is.
    const std::string text = compiled_text(compiled);
    if (text != r.procedure_snapshot || sha256_hex(text) != r.procedure_sha256) {
        return make_error(Errc::invalid_state,
                          "the journal's copies of the files of " + r.procedure_file +
                              " do not make up its chained procedure snapshot (SHA-256 " +
                              r.procedure_sha256 + "): run gyrocal verify");
    }
    return std::move(compiled.plan);
}

}  // namespace gyrocal::daemon
