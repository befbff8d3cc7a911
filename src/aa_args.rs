//! Command-line options for anti-aliasing (`texrast render --ssaa/--msaa ...`),
//! flattened into the render arguments, and their translation into
//! [`AaSettings`].

use clap::{Args, ValueEnum};
use rasterizer::aa::{AaMode, AaSettings};
use rasterizer::positions::SamplePattern;
use rasterizer::resolve::Encoding;
use texunit::kernel::Kernel1d;

/// Sample-position patterns for `--pattern`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PatternArg {
    /// Regular K×K grid, optionally jittered (`--jitter`).
    Grid,
    /// Rotated grid: one sample in every sub-row and sub-column (N-rooks).
    Rotated,
    /// Scrambled (0,2)-sequence (K = 1, 2, 4, 8).
    Sobol,
}

/// Reconstruction filters for `--resolve`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ResolveArg {
    /// Box (radius 0.5 = the average of the pixel's samples).
    Box,
    /// Tent / triangle (radius 1).
    Tent,
    /// Truncated Gaussian (sigma 0.5, radius 3 sigma).
    Gaussian,
    /// Mitchell–Netravali cubic (B = C = 1/3 unless given).
    Mitchell,
    /// Catmull–Rom (Mitchell–Netravali with B = 0, C = 1/2).
    CatmullRom,
    /// Lanczos windowed sinc (a = 3).
    Lanczos,
}

/// How the target encodes colour, for `--resolve-encoding`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EncodingArg {
    /// Linear UNORM (the target today): filter the bytes as stored.
    Linear,
    /// sRGB: decode to linear light, filter, encode.
    Srgb,
}

/// Anti-aliasing options.
#[derive(Args, Debug, Clone, PartialEq)]
pub struct AaArgs {
    /// Supersample with K×K samples per pixel, K in 1..=8 (the sample grid is
    /// K·W × K·H and must stay within 16384 per side).
    #[arg(long, value_name = "K")]
    pub ssaa: Option<u32>,
    /// Multisample with N = 2, 4 or 8 samples per pixel at the standard
    /// positions (coverage and depth per sample, shading once per quad).
    #[arg(long, value_name = "N", conflicts_with = "ssaa")]
    pub msaa: Option<u32>,
    /// SSAA sample positions.
    #[arg(long, value_enum, default_value_t = PatternArg::Grid)]
    pub pattern: PatternArg,
    /// Jitter of the grid pattern in [0, 1]: 0 regular, 1 stratified.
    #[arg(long, value_name = "J")]
    pub jitter: Option<f32>,
    /// Seed of the sample-position hash.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Reconstruction filter of the resolve.
    #[arg(long, value_enum, default_value_t = ResolveArg::Box)]
    pub resolve: ResolveArg,
    /// Radius (in output pixels) of the box, tent or Gaussian filter.
    #[arg(long, value_name = "R")]
    pub filter_radius: Option<f32>,
    /// Standard deviation (output pixels) of the Gaussian filter.
    #[arg(long, value_name = "SIGMA")]
    pub gaussian_sigma: Option<f32>,
    /// Mitchell–Netravali B (default 1/3).
    #[arg(long, value_name = "B")]
    pub mitchell_b: Option<f32>,
    /// Mitchell–Netravali C (default 1/3).
    #[arg(long, value_name = "C")]
    pub mitchell_c: Option<f32>,
    /// Lanczos lobes a (radius a; default 3).
    #[arg(long, value_name = "A")]
    pub lanczos_a: Option<u32>,
    /// Colour encoding of the target; the resolve filters in linear light.
    #[arg(long, value_enum, default_value_t = EncodingArg::Linear)]
    pub resolve_encoding: EncodingArg,
}

/// An option that does not fit the others.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct AaArgsError(String);

impl AaArgs {
    /// The settings these options describe, validated.
    ///
    /// # Errors
    /// [`AaArgsError`] for an option that does not apply (e.g. `--jitter`
    /// without `--ssaa`, `--filter-radius` with `--resolve mitchell`) or an
    /// invalid value (K, N, J, radius, sigma, B, C, a).
    pub fn settings(&self) -> Result<AaSettings, AaArgsError> {
        let err = |s: &str| Err(AaArgsError(s.to_owned()));
        let mode = match (self.ssaa, self.msaa) {
            (Some(k), None) => AaMode::Ssaa { k },
            (None, Some(n)) => AaMode::Msaa { n },
            (None, None) => AaMode::Off,
            (Some(_), Some(_)) => return err("--ssaa and --msaa cannot be combined"),
        };
        let defaults = AaArgs {
            ssaa: self.ssaa,
            msaa: self.msaa,
            ..Self::off()
        };
        if mode == AaMode::Off && *self != defaults {
            return err("anti-aliasing options need --ssaa K or --msaa N");
        }
        if !matches!(mode, AaMode::Ssaa { .. })
            && (self.pattern != PatternArg::Grid || self.jitter.is_some())
        {
            return err("--pattern and --jitter apply to --ssaa only");
        }
        let pattern = match self.pattern {
            PatternArg::Grid => SamplePattern::Grid {
                jitter: self.jitter.unwrap_or(0.0),
            },
            _ if self.jitter.is_some() => return err("--jitter applies to --pattern grid only"),
            PatternArg::Rotated => SamplePattern::Rotated,
            PatternArg::Sobol => SamplePattern::Sobol,
        };
        let takes_radius = matches!(
            self.resolve,
            ResolveArg::Box | ResolveArg::Tent | ResolveArg::Gaussian
        );
        if self.filter_radius.is_some() && !takes_radius {
            return err("--filter-radius applies to --resolve box, tent or gaussian");
        }
        if self.gaussian_sigma.is_some() && self.resolve != ResolveArg::Gaussian {
            return err("--gaussian-sigma applies to --resolve gaussian");
        }
        if (self.mitchell_b.is_some() || self.mitchell_c.is_some())
            && self.resolve != ResolveArg::Mitchell
        {
            return err("--mitchell-b/--mitchell-c apply to --resolve mitchell");
        }
        if self.lanczos_a.is_some() && self.resolve != ResolveArg::Lanczos {
            return err("--lanczos-a applies to --resolve lanczos");
        }
        let kernel = match self.resolve {
            ResolveArg::Box => Kernel1d::Box {
                radius: self.filter_radius.unwrap_or(0.5),
            },
            ResolveArg::Tent => Kernel1d::Tent {
                radius: self.filter_radius.unwrap_or(1.0),
            },
            ResolveArg::Gaussian => {
                let sigma = self.gaussian_sigma.unwrap_or(0.5);
                Kernel1d::Gaussian {
                    sigma,
                    radius: self.filter_radius.unwrap_or(3.0 * sigma),
                }
            }
            ResolveArg::Mitchell => Kernel1d::Mitchell {
                b: self.mitchell_b.unwrap_or(1.0 / 3.0),
                c: self.mitchell_c.unwrap_or(1.0 / 3.0),
            },
            ResolveArg::CatmullRom => Kernel1d::catmull_rom(),
            ResolveArg::Lanczos => Kernel1d::Lanczos {
                a: self.lanczos_a.unwrap_or(3),
            },
        };
        let settings = AaSettings {
            mode,
            pattern,
            seed: self.seed,
            kernel,
            encoding: match self.resolve_encoding {
                EncodingArg::Linear => Encoding::Linear,
                EncodingArg::Srgb => Encoding::Srgb,
            },
        };
        settings
            .validate()
            .map_err(|e| AaArgsError(e.to_string()))?;
        Ok(settings)
    }

    /// No anti-aliasing, every option at its default.
    #[must_use]
    pub fn off() -> Self {
        Self {
            ssaa: None,
            msaa: None,
            pattern: PatternArg::Grid,
            jitter: None,
            seed: 0,
            resolve: ResolveArg::Box,
            filter_radius: None,
            gaussian_sigma: None,
            mitchell_b: None,
            mitchell_c: None,
            lanczos_a: None,
            resolve_encoding: EncodingArg::Linear,
        }
    }

    /// A short label of the mode, pattern and filter, e.g.
    /// `ssaa4/grid/mitchell`, `msaa4/catmull-rom`, or `off`.
    #[must_use]
    pub fn label(settings: &AaSettings) -> String {
        let filter = if settings.kernel == Kernel1d::catmull_rom() {
            "catmull-rom"
        } else {
            settings.kernel.name()
        };
        match settings.mode {
            AaMode::Off => "off".to_owned(),
            AaMode::Ssaa { k } => format!("ssaa{k}/{}/{filter}", settings.pattern.name()),
            AaMode::Msaa { n } => format!("msaa{n}/{filter}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<AaSettings, AaArgsError> {
        #[derive(clap::Parser, Debug)]
        struct Cli {
            #[command(flatten)]
            aa: AaArgs,
        }
        let mut v = vec!["t"];
        v.extend_from_slice(args);
        <Cli as clap::Parser>::try_parse_from(v)
            .map_err(|e| AaArgsError(e.to_string()))?
            .aa
            .settings()
    }

    #[test]
    fn defaults_are_off_and_box() {
        assert_eq!(parse(&[]).unwrap(), AaSettings::default());
        let s = parse(&["--ssaa", "4", "--resolve", "mitchell"]).unwrap();
        assert_eq!(s.mode, AaMode::Ssaa { k: 4 });
        assert_eq!(s.kernel, Kernel1d::mitchell_default());
        let s = parse(&["--msaa", "4", "--resolve", "catmull-rom"]).unwrap();
        assert_eq!(s.kernel, Kernel1d::catmull_rom());
        let s = parse(&[
            "--ssaa",
            "2",
            "--resolve",
            "gaussian",
            "--gaussian-sigma",
            "0.4",
        ])
        .unwrap();
        assert_eq!(
            s.kernel,
            Kernel1d::Gaussian {
                sigma: 0.4,
                radius: 3.0 * 0.4
            }
        );
    }

    #[test]
    fn invalid_and_misplaced_options_are_errors() {
        for bad in [
            &["--ssaa", "0"][..],
            &["--ssaa", "9"],
            &["--msaa", "3"],
            &["--ssaa", "2", "--msaa", "4"],
            &["--ssaa", "2", "--jitter", "1.5"],
            &["--ssaa", "2", "--jitter", "NaN"],
            &["--jitter", "0.5"],
            &["--resolve", "mitchell"],
            &["--msaa", "4", "--jitter", "1"],
            &["--ssaa", "3", "--pattern", "sobol"],
            &["--ssaa", "2", "--pattern", "rotated", "--jitter", "1"],
            &[
                "--ssaa",
                "2",
                "--resolve",
                "mitchell",
                "--filter-radius",
                "3",
            ],
            &["--ssaa", "2", "--filter-radius", "0"],
            &["--ssaa", "2", "--filter-radius", "inf"],
            &[
                "--ssaa",
                "2",
                "--resolve",
                "gaussian",
                "--gaussian-sigma",
                "-1",
            ],
            &["--ssaa", "2", "--gaussian-sigma", "1"],
            &[
                "--ssaa",
                "2",
                "--resolve",
                "mitchell",
                "--mitchell-b",
                "NaN",
            ],
            &["--ssaa", "2", "--resolve", "lanczos", "--lanczos-a", "0"],
            &["--ssaa", "2", "--resolve", "lanczos", "--lanczos-a", "99"],
            &["--ssaa", "-1"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
    }
}
