# The two commands of the README.
.PHONY: serve test test-slurm page bench reproduce presets figures
serve:   ## set up, build the dashboard, serve it on http://127.0.0.1:8080
	bash scripts/serve.sh
test:    ## set up and run every test: native, wasm in headless Chromium, end-to-end
	bash scripts/test.sh
test-slurm: ## a one-node Slurm cluster on this machine runs a study as a job array (root; installs slurm-wlm)
	bash scripts/cluster/slurm-localhost-test.sh
page:    ## release build into dist/ and print the wasm size
	bash scripts/setup.sh && bash scripts/build-page.sh
bench:   ## criterion benchmarks (native)
	cargo bench -p xytune-core
reproduce: ## the paper's Table 2 reproduction
	cargo run --release -p xytune-rig -- reproduce
presets: ## regenerate assets/scenarios/*.json and assets/studies/*.json from the code's presets
	cargo build -q --release -p xytune-rig
	for n in $$(target/release/xytune preset --list); do \
	  target/release/xytune preset $$n > assets/scenarios/$$n.json; done
	mkdir -p assets/studies
	for n in $$(target/release/xytune study preset --list); do \
	  target/release/xytune study preset $$n > assets/studies/$$n.json; done
figures: ## regenerate the comparison tables in README.md and docs/reproduction.md
	bash scripts/figures.sh
