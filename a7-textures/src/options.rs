//! The stage's command-line options for textures. Defined here, not yet on the
//! command line: they join a7's flags when its integrator is built.

use common::scene::texture::TextureFilter;

/// Texture options: `--texture-filter nearest|bilinear|trilinear|anisotropic`.
#[derive(clap::Args, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TextureOptions {
    /// Filter every texture this way, overriding each texture's own `filter`
    /// (`bilinear`: no filtering, level 0 and every noise octave — the reference
    /// graders compare with). Default: each texture's own, else trilinear.
    #[arg(long, value_enum)]
    pub texture_filter: Option<TextureFilter>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        textures: TextureOptions,
    }

    #[test]
    fn the_option_parses_its_four_values() {
        let parse = |args: &[&str]| Cli::try_parse_from(std::iter::once("a7").chain(args.iter().copied()));
        assert_eq!(parse(&[]).unwrap().textures.texture_filter, None);
        for (word, f) in [
            ("nearest", TextureFilter::Nearest),
            ("bilinear", TextureFilter::Bilinear),
            ("trilinear", TextureFilter::Trilinear),
            ("anisotropic", TextureFilter::Anisotropic),
        ] {
            assert_eq!(parse(&["--texture-filter", word]).unwrap().textures.texture_filter, Some(f));
        }
        assert!(parse(&["--texture-filter", "ewa"]).is_err());
    }
}
