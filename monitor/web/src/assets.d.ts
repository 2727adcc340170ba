// esbuild bundles the style sheets imported by main.ts into app.css
declare module "*.css";
