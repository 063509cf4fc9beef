#pragma once
// The 77 French sentences of the thesis's appendix ("le corpus « 77 phrases »"): 68
// articulatorily balanced sentences (Bothorel et al. 1986) and 9 phonetically balanced ones
// (Combescure 1981), the test material of the tracker (thesis section 4.2.1). Compiled into
// the library from corpora/data/sentences-fr.tsv (columns id, set, text).

#include <string>
#include <string_view>
#include <vector>

namespace plavis::speaker {

struct Sentence {
  int id = 0;        ///< 1 … 77, in the appendix's order
  std::string set;   ///< "articulatory" (1 … 68) or "phonetic" (69 … 77)
  std::string text;  ///< as printed in the thesis (UTF-8)
};

/// The 77 sentences, in order (parsed once from the embedded file).
const std::vector<Sentence>& ThesisSentences();

/// Sentence `id`; throws InputError naming `option` unless 1 ≤ id ≤ 77.
const Sentence& ThesisSentence(int id, std::string_view option = "--sentence");

/// Parses a sentence table (header `id set text`, tab-separated, `#` comments and blank lines
/// skipped; ids 1, 2, … in order, set articulatory or phonetic, text not empty). Throws
/// InputError naming `name`, the line and the field at fault.
std::vector<Sentence> ParseSentences(std::string_view tsv, std::string_view name);

/// The words of a sentence as written: its blank-separated tokens without their punctuation
/// (. , ; : ! ? quotes, brackets), tokens without a letter dropped; hyphens and apostrophes stay
/// inside a word ("Tiens-toi assis." → Tiens-toi, assis; "Comment l'as-tu su?" → Comment,
/// l'as-tu, su), as espeak-ng's word events (the TextGrid's words tier) count them.
std::vector<std::string> SentenceWords(std::string_view text);

}  // namespace plavis::speaker
