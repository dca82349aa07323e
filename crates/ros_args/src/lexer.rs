//! The lexer rcl uses for remap rules, `-p` rules and `--log-level name:=level`.
//!
//! Lexemes (rcl `lexer.c`): `~/`, `rosservice://`, `rostopic://`, `:`, `__node` / `__name`,
//! `__ns`, `:=`, `\1`..`\9`, a token, `/`, `*`, `**`, `.`. A token starts with a letter, or
//! with `_` followed by a letter or digit (a lone `_` is a token too), continues with letters
//! and digits, and may contain single underscores; `__` ends a token.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Lexeme {
    Eof,
    TildeSlash,
    UrlService,
    UrlTopic,
    Colon,
    Node,
    Ns,
    Separator,
    Backref,
    Token,
    ForwardSlash,
    WildOne,
    WildMulti,
    Dot,
    /// Not the start of any lexeme.
    None,
}

impl Lexeme {
    pub(crate) fn describe(self) -> &'static str {
        match self {
            Lexeme::Eof => "end of text",
            Lexeme::TildeSlash => "'~/'",
            Lexeme::UrlService => "'rosservice://'",
            Lexeme::UrlTopic => "'rostopic://'",
            Lexeme::Colon => "':'",
            Lexeme::Node => "'__node'",
            Lexeme::Ns => "'__ns'",
            Lexeme::Separator => "':='",
            Lexeme::Backref => "a backreference",
            Lexeme::Token => "a name token",
            Lexeme::ForwardSlash => "'/'",
            Lexeme::WildOne => "'*'",
            Lexeme::WildMulti => "'**'",
            Lexeme::Dot => "'.'",
            Lexeme::None => "an invalid character",
        }
    }
}

/// Returns the lexeme starting at byte `pos` and its length in bytes.
pub(crate) fn lex_at(s: &str, pos: usize) -> (Lexeme, usize) {
    let b = s.as_bytes();
    let Some(&c) = b.get(pos) else {
        return (Lexeme::Eof, 0);
    };
    let next = b.get(pos + 1).copied();
    // Every lexeme but `None` is ASCII, and `None` spans its whole character: `pos` is always
    // on a character boundary (a `None` of one byte inside a multi-byte character made the
    // next `&s[pos..]` panic: found by fuzz/run ros_args).
    let rest = s.get(pos..).unwrap_or("");
    match c {
        b'/' => (Lexeme::ForwardSlash, 1),
        b'.' => (Lexeme::Dot, 1),
        b'\\' => match next {
            Some(b'1'..=b'9') => (Lexeme::Backref, 2),
            _ => (Lexeme::None, 1),
        },
        b'~' => match next {
            Some(b'/') => (Lexeme::TildeSlash, 2),
            _ => (Lexeme::None, 1),
        },
        b':' => match next {
            Some(b'=') => (Lexeme::Separator, 2),
            _ => (Lexeme::Colon, 1),
        },
        b'*' => match next {
            Some(b'*') => (Lexeme::WildMulti, 2),
            _ => (Lexeme::WildOne, 1),
        },
        b'_' if next == Some(b'_') => {
            if rest.starts_with("__ns") {
                (Lexeme::Ns, 4)
            } else if rest.starts_with("__node") || rest.starts_with("__name") {
                (Lexeme::Node, 6)
            } else {
                (Lexeme::None, 1)
            }
        }
        b'r' if rest.starts_with("rostopic://") => (Lexeme::UrlTopic, 11),
        b'r' if rest.starts_with("rosservice://") => (Lexeme::UrlService, 13),
        c if c == b'_' || c.is_ascii_alphabetic() => (Lexeme::Token, token_len(b, pos)),
        _ => (Lexeme::None, rest.chars().next().map_or(1, char::len_utf8)),
    }
}

/// Length of the token starting at `pos` (which is a letter or `_`).
fn token_len(b: &[u8], pos: usize) -> usize {
    let mut i = pos;
    // After an underscore only a letter or digit continues the token.
    let mut after_underscore = b[i] == b'_';
    i += 1;
    while let Some(&c) = b.get(i) {
        if c.is_ascii_alphanumeric() {
            after_underscore = false;
            i += 1;
        } else if c == b'_' && !after_underscore {
            after_underscore = true;
            i += 1;
        } else {
            break;
        }
    }
    i - pos
}

/// A cursor over a string with one- and two-lexeme lookahead.
pub(crate) struct Lookahead<'a> {
    text: &'a str,
    pos: usize,
}

impl<'a> Lookahead<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Lookahead { text, pos: 0 }
    }

    pub(crate) fn peek(&self) -> Lexeme {
        lex_at(self.text, self.pos).0
    }

    pub(crate) fn peek2(&self) -> (Lexeme, Lexeme) {
        let (a, n) = lex_at(self.text, self.pos);
        let b = if a == Lexeme::Eof {
            Lexeme::Eof
        } else {
            lex_at(self.text, self.pos + n).0
        };
        (a, b)
    }

    /// Consumes the next lexeme and returns it with its text.
    pub(crate) fn accept(&mut self) -> (Lexeme, &'a str) {
        let (l, n) = lex_at(self.text, self.pos);
        let start = self.pos;
        self.pos += n;
        (l, &self.text[start..self.pos])
    }

    /// Consumes the next lexeme if it is `want`, else reports what was found.
    pub(crate) fn expect(&mut self, want: Lexeme) -> Result<&'a str, String> {
        let found = self.peek();
        if found == want {
            Ok(self.accept().1)
        } else {
            Err(format!(
                "expected {} at offset {}, found {}",
                want.describe(),
                self.pos,
                found.describe()
            ))
        }
    }

    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    pub(crate) fn text_from(&self, start: usize) -> &'a str {
        &self.text[start..self.pos]
    }

    pub(crate) fn rest(&self) -> &'a str {
        &self.text[self.pos..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// fuzz/run ros_args: a non-ASCII character where a lexeme starts was consumed one byte at
    /// a time, and the next lexeme's slice panicked inside the character.
    #[test]
    fn a_non_ascii_character_is_one_invalid_lexeme() {
        let s = "\u{4ce}__ns";
        assert_eq!(lex_at(s, 0), (Lexeme::None, 2));
        assert_eq!(lex_at(s, 2), (Lexeme::Ns, 4));
        // the command line the fuzzer found: a deprecated-form remap rule, refused cleanly
        let argv = [
            "prog",
            "--ros-args",
            "-r",
            "\u{4ce}\u{1}__ns:=/robothe~gth:=0.03",
        ];
        assert!(crate::parse_args(argv).is_err());
        let argv = ["prog", "\u{4ce}\u{1}__ns:=/robot"];
        let _ = crate::parse_args(argv);
        assert!(crate::parse_remap_rule("\u{e9}t\u{e9}:=/x").is_err());
    }

    fn lexemes(s: &str) -> Vec<(Lexeme, String)> {
        let mut la = Lookahead::new(s);
        let mut out = vec![];
        loop {
            let (l, t) = la.accept();
            if l == Lexeme::Eof {
                break;
            }
            out.push((l, t.to_string()));
            if l == Lexeme::None {
                break;
            }
        }
        out
    }

    #[test]
    fn tokens_and_punctuation() {
        use Lexeme::*;
        let got = lexemes("node:~/foo_bar/b2:=/x");
        let kinds: Vec<Lexeme> = got.iter().map(|x| x.0).collect();
        assert_eq!(
            kinds,
            vec![
                Token,
                Colon,
                TildeSlash,
                Token,
                ForwardSlash,
                Token,
                Separator,
                ForwardSlash,
                Token
            ]
        );
        assert_eq!(got[3].1, "foo_bar");
    }

    #[test]
    fn double_underscore_splits_tokens() {
        let got = lexemes("foo__bar");
        assert_eq!(got[0], (Lexeme::Token, "foo_".to_string()));
        assert_eq!(got[1], (Lexeme::Token, "_bar".to_string()));
        assert_eq!(lexemes("_a")[0], (Lexeme::Token, "_a".to_string()));
        assert_eq!(lexemes("_")[0], (Lexeme::Token, "_".to_string()));
        assert_eq!(lexemes("a_")[0], (Lexeme::Token, "a_".to_string()));
    }

    #[test]
    fn keywords_and_urls() {
        assert_eq!(lexemes("__ns")[0].0, Lexeme::Ns);
        assert_eq!(lexemes("__node")[0].0, Lexeme::Node);
        assert_eq!(lexemes("__name")[0].0, Lexeme::Node);
        assert_eq!(lexemes("rostopic://a")[0].0, Lexeme::UrlTopic);
        assert_eq!(lexemes("rosservice://a")[0].0, Lexeme::UrlService);
        assert_eq!(
            lexemes("rostopic:/a")[0],
            (Lexeme::Token, "rostopic".into())
        );
        assert_eq!(lexemes("**")[0].0, Lexeme::WildMulti);
        assert_eq!(lexemes("*")[0].0, Lexeme::WildOne);
        assert_eq!(lexemes("\\3")[0].0, Lexeme::Backref);
        assert_eq!(lexemes("9")[0].0, Lexeme::None);
    }
}
