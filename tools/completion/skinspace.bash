# bash completion for skinspace (commands, their options, file and choice arguments).
# Use: source tools/completion/skinspace.bash, or install it as
# /usr/share/bash-completion/completions/skinspace (the install rules do).
# Keep in step with `skinspace help COMMAND` when options change.

_skinspace() {
    local cur prev cmd i
    COMPREPLY=()
    cur="${COMP_WORDS[COMP_CWORD]}"
    prev="${COMP_WORDS[COMP_CWORD-1]}"
    local commands="color absorption simulate bake merge info forward invert build-cache reconstruct edit demo report train-mlp calibrate help"
    cmd=""
    for ((i = 1; i < COMP_CWORD; i++)); do
        if [[ "${COMP_WORDS[i]}" != -* ]]; then cmd="${COMP_WORDS[i]}"; break; fi
    done
    if [[ -z "$cmd" ]]; then
        COMPREPLY=($(compgen -W "$commands --help --version" -- "$cur"))
        return
    fi
    local opts=""
    case "$cmd" in
        color) opts="--illuminant --observer" ;;
        absorption) opts="--melanin --eumelanin-ratio --blood --oxygenation --wavelengths --model" ;;
        simulate) opts="--melanin --eumelanin-ratio --blood --oxygenation --thickness-um --walks --estimator --boundary --seed --wavelengths --model" ;;
        bake) opts="--config -o --output --shard --quiet --keep-checkpoints --force --yes" ;;
        merge) opts="-o --output" ;;
        info) opts="--json" ;;
        forward) opts="--table --params-csv --spectrum --method --mlp -o --output" ;;
        invert) opts="--table --rgb-csv --colorspace --ocio-config --output-colorspace --method --mlp --refine --mask --layer --previews --compression --zip-level --float --strip-rows --parallel-tiles --unoccluded-prior --prior --layout --exposure -q --quiet -o --output" ;;
        build-cache) opts="--table --resolution --min-occlusion -o --output -q --quiet" ;;
        reconstruct) opts="-o --output --table --force-table --output-colorspace --colorspace --ocio-config --bands --illuminant --occlusion --compression -q --quiet" ;;
        edit) opts="-o --output --table --force-table --preset --melanin --eumelanin-ratio --blood --oxygenation --thickness-um --occlusion --mask --feather --compression" ;;
        demo) opts="-o --output --table --size --seed --method --previews -q --quiet" ;;
        report) opts="--table --spectra --maps -o --output -q --quiet" ;;
        train-mlp) opts="--table -o --output --seed --samples --typical-fraction --encoder-hidden --decoder-hidden --decoder-epochs --encoder-epochs --batch --learning-rate --min-occlusion --color-weight --w-param --w-cycle --w-smooth --smooth-step -q --quiet" ;;
        calibrate) opts="--spectra --report-on --config -o --output --folds --bootstrap --walks --min-bands --fold-models --no-effects -q --quiet" ;;
        help) COMPREPLY=($(compgen -W "$commands" -- "$cur")); return ;;
    esac
    case "$prev" in
        --method) COMPREPLY=($(compgen -W "cache flann mlp" -- "$cur")); return ;;
        --refine) COMPREPLY=($(compgen -W "never untrusted always" -- "$cur")); return ;;
        --layout) COMPREPLY=($(compgen -W "multi per-map" -- "$cur")); return ;;
        --occlusion) [[ "$cmd" == reconstruct ]] && { COMPREPLY=($(compgen -W "keep remove" -- "$cur")); return; } ;;
        --preset) COMPREPLY=($(compgen -W "tan blush pallor deocclude" -- "$cur")); return ;;
        --compression) COMPREPLY=($(compgen -W "piz zip zips rle none" -- "$cur")); return ;;
        --ocio-config) COMPREPLY=($(compgen -W "skinspace aces-cg" -- "$cur") $(compgen -f -X '!*.ocio' -- "$cur")); return ;;
        --table) COMPREPLY=($(compgen -f -X '!*.h5' -- "$cur")); return ;;
        --config) COMPREPLY=($(compgen -f -X '!*.toml' -- "$cur")); return ;;
    esac
    if [[ "$cmd" == report && "$prev" == report ]]; then
        COMPREPLY=($(compgen -W "gamut similarity metamerism" -- "$cur"))
        return
    fi
    if [[ "$cur" == -* ]]; then
        COMPREPLY=($(compgen -W "$opts --help" -- "$cur"))
    else
        COMPREPLY=($(compgen -f -- "$cur"))
    fi
}
complete -o filenames -F _skinspace skinspace
